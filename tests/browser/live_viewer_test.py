#!/usr/bin/env python3
"""The live viewer in headless Chromium: the page loads with the token, the first frame
arrives, a drag changes the view, the lossless still after it equals the single-process
render of the camera the server reports (and so does Save's EXR), requests without the
token get 403, hostile socket messages close only their own socket, nothing renders while
idle, and SIGTERM to rank 0 ends every rank cleanly.

usage: live_viewer_test.py --viewer V --compare C --workdir D [--layout 2x2] [-- LAUNCHER...]
"""
import argparse
import base64
import json
import os
import subprocess
import sys
import time
import urllib.error
import urllib.request

try:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.actions.wheel_input import ScrollOrigin
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select
except ImportError:
    print("skipped: python3-selenium is not installed (scripts/install-deps)")
    sys.exit(77)
if not (os.path.exists("/usr/bin/chromium") and os.path.exists("/usr/bin/chromedriver")):
    print("skipped: chromium and chromium-driver are not installed (scripts/install-deps)")
    sys.exit(77)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from live_page import LiveServer, open_browser, wait_for  # noqa: E402

SIZE = "320x240"


def http_status(url):
    try:
        with urllib.request.urlopen(url, timeout=10) as response:
            return response.status
    except urllib.error.HTTPError as e:
        return e.code


def check_refusals(server):
    base, query = server.base(), server.token_query()
    cases = {
        f"{base}/": 403,
        f"{base}/?token=wrong": 403,
        f"{base}/ws": 403,
        f"{base}/live.js": 403,
        f"{base}/../../etc/passwd?{query}": 404,
        f"{base}/etc/passwd?{query}": 404,
        f"{base}/?{query}": 200,
    }
    for url, expected in cases.items():
        got = http_status(url)
        assert got == expected, f"{url}: HTTP {got}, expected {expected}"


def drag(driver, canvas, steps=12, dx=12, dy=3):
    chain = ActionChains(driver).move_to_element(canvas).click_and_hold()
    for _ in range(steps):
        chain = chain.move_by_offset(dx, dy).pause(0.03)
    chain.release().perform()


def wait_for_still_of_last_input(driver, what):
    wait_for(driver, "sbLive.input >= 1", what="input sent")
    return wait_for(driver, "(() => { const h = sbLive.lastHeader; return h && h.kind == 'png' && h.input == sbLive.input"
                            " && sbLive.still(); })()", what=what)


def render_reference(viewer, view, workdir, name):
    keyframes = {"keyframes": [{"frame": 0, **{k: view[k] for k in ("azimuth", "elevation", "distance", "pan_right", "pan_up")}}]}
    path_file = os.path.join(workdir, name + ".json")
    with open(path_file, "w") as f:
        json.dump(keyframes, f)
    out = os.path.join(workdir, name + "_%04d.exr")
    subprocess.run([viewer, "--camera", path_file, "--frames", "1", "--size", SIZE, "--out", out], check=True,
                   stdout=subprocess.DEVNULL)
    return out.replace("%04d", "0000")


def compare(tool, *args):
    result = subprocess.run([tool, *args], capture_output=True, text=True)
    assert result.returncode == 0, f"compare_images {' '.join(args)}: {result.stderr.strip()}"


VIEW = '"input":1,"elevation":0,"distance":1,"pan_right":0,"pan_up":0'
HOSTILE = {  # sent as text, except "binary"
    "over 64 KiB": '{"type":"view","pad":"' + "x" * 70000 + '"}',
    "not JSON": "hello",
    "NaN": '{"type":"view","azimuth":NaN,' + VIEW + "}",
    "huge value": '{"type":"view","azimuth":1e300,' + VIEW + "}",
    "infinite value": '{"type":"view","azimuth":1e999,' + VIEW + "}",
    "unknown field": '{"type":"view","azimuth":0,"path":"/etc/passwd",' + VIEW + "}",
    "unknown type": '{"type":"open","path":"/etc/passwd"}',
    "size not offered": '{"type":"settings","overlay":false,"render_feedback":true,"sparse":true,"size":"16384x16384"}',
    "binary": None,
}


def still_after(driver, action, what):
    """Runs action (which sends input) and returns the still that answers it."""
    inputs = driver.execute_script("return sbLive.input")
    rendered = driver.execute_script("return sbLive.lastHeader.rendered")
    action()
    wait_for(driver, f"sbLive.input > {inputs} || sbLive.lastHeader.rendered > {rendered}", what=what)
    return wait_for(driver, f"(() => {{ const h = sbLive.lastHeader; return h && h.kind == 'png' && h.rendered > {rendered}"
                            " && h.input == sbLive.input && sbLive.still(); })()", what=what)


def check_controls(driver, canvas):
    before = driver.execute_script("return sbLive.lastHeader.view")
    zoomed = still_after(driver, lambda: ActionChains(driver).scroll_to_element(canvas).scroll_from_origin(
        ScrollOrigin.from_element(canvas), 0, 300).perform(), "a still after the wheel")["header"]["view"]
    assert zoomed["distance"] > before["distance"], f"the wheel did not zoom out: {before} -> {zoomed}"
    panned = still_after(driver, lambda: ActionChains(driver).key_down(Keys.SHIFT).move_to_element(canvas).click_and_hold()
                         .move_by_offset(30, 20).pause(0.05).move_by_offset(30, 20).release().key_up(Keys.SHIFT).perform(),
                         "a still after shift-drag")["header"]["view"]
    assert panned["pan_right"] != zoomed["pan_right"] and panned["azimuth"] == zoomed["azimuth"], f"no pan: {zoomed} -> {panned}"
    reset = still_after(driver, lambda: ActionChains(driver).send_keys("r").perform(), "a still after R")["header"]["view"]
    start = driver.execute_script("return sbLive.hello.start_view")
    assert all(abs(reset[k] - start[k]) < 1e-6 for k in start), f"R did not reset: {reset} vs {start}"
    toggle = driver.find_element(By.ID, "overlay")
    if driver.execute_script("return sbLive.hello.overlay_available"):
        plain = driver.execute_script("return sbLive.still().png")
        overlay = still_after(driver, toggle.click, "a still with the overlay")
        assert overlay["header"]["overlay"] and overlay["png"] != plain, "the overlay toggle changed nothing"
        still_after(driver, toggle.click, "a still without the overlay")
    else:
        assert not toggle.is_enabled(), "one process has no owners, yet the overlay toggle is on offer"

    Select(driver.find_element(By.ID, "size")).select_by_value("640x480")
    bigger = wait_for(driver, "sbLive.lastHeader.kind == 'png' && sbLive.lastHeader.size == '640x480' && sbLive.lastHeader",
                      what="a 640x480 still")
    assert (bigger["width"], bigger["height"]) == (640, 480), bigger
    Select(driver.find_element(By.ID, "size")).select_by_value(SIZE)
    wait_for(driver, f"sbLive.lastHeader.kind == 'png' && sbLive.lastHeader.size == '{SIZE}'", what="the size back")


def check_hostile_sockets(driver):
    """Each bad message on a socket of its own must close that socket; the page's stays."""
    script = """
      const done = arguments[arguments.length - 1];
      const cases = arguments[0];
      const results = {};
      let left = Object.keys(cases).length;
      for (const [name, payload] of Object.entries(cases)) {
        const ws = new WebSocket(`ws://${location.host}/ws${location.search}`);
        const timer = setTimeout(() => { results[name] = 'still open'; ws.close(); if (--left == 0) done(results); }, 20000);
        ws.onopen = () => ws.send(payload === null ? new Uint8Array([1, 2, 3]) : payload);
        ws.onclose = (e) => { clearTimeout(timer); results[name] = 'closed ' + e.code; if (--left == 0) done(results); };
      }"""
    driver.set_script_timeout(60)
    results = driver.execute_async_script(script, HOSTILE)
    for name, result in results.items():
        assert result.startswith("closed"), f"hostile message ({name}): {result}"
    assert driver.execute_script("return sbLive.connected"), "the page's own socket closed"


def session_cpu_seconds(session):
    """CPU seconds of every viewer process of the job (rank 0 and the render ranks)."""
    ticks = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmdline = f.read()
        except OSError:
            continue
        if int(fields[3]) == session and b"sortboth-viewer" in cmdline:  # fields[3]: session id
            total += (int(fields[11]) + int(fields[12])) / ticks  # utime + stime
    return total


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--viewer", required=True)
    parser.add_argument("--compare", required=True)
    parser.add_argument("--workdir", required=True)
    parser.add_argument("--layout", default="2x2")
    parser.add_argument("launcher", nargs="*")
    args = parser.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    save_dir = os.path.join(args.workdir, "saved")
    command = args.launcher + [args.viewer, "--layout", args.layout, "--serve", "0", "--size", SIZE, "--save-dir", save_dir]
    if not args.launcher:
        command.remove("--layout"), command.remove(args.layout)
    server = LiveServer(command)
    driver = None
    try:
        check_refusals(server)
        print("refusals: ok (403 without the token, 404 for other paths)")
        driver = open_browser()
        driver.get(server.url)
        wait_for(driver, "window.sbLive && sbLive.stills >= 1 && sbLive.still()", what="the first frame")
        first = driver.execute_script("return sbLive.still()")
        status = driver.find_element(By.ID, "status").text
        assert "layout" in status and "fps" in status, status
        print("first frame: ok,", status)

        canvas = driver.find_element(By.ID, "frame")
        drag(driver, canvas)
        still = wait_for_still_of_last_input(driver, "the still after the drag")
        assert still["header"]["view"] != first["header"]["view"], "the drag did not change the view"
        assert still["png"] != first["png"], "the image did not change"
        moving = driver.execute_script("return sbLive.frames - sbLive.stills")
        assert moving >= 1, "no JPEG frame while dragging"
        print(f"drag: ok, view {first['header']['view']} -> {still['header']['view']}, {moving} JPEG frames")

        png = os.path.join(args.workdir, "still.png")
        with open(png, "wb") as f:
            f.write(base64.b64decode(still["png"]))
        reference = render_reference(args.viewer, still["header"]["view"], args.workdir, "reference")
        compare(args.compare, "--rgb", reference, png)
        print("still == single-process render of the reported camera: ok")

        driver.find_element(By.ID, "save").click()
        saved = wait_for(driver, "sbLive.saved", what="Save")
        compare(args.compare, os.path.join(save_dir, saved), reference)
        wait_for(driver, "document.getElementById('download').download", what="the PNG download link")
        print(f"save: ok, {saved} == reference bit for bit")

        check_controls(driver, canvas)
        print("wheel zooms, shift-drag pans, R resets, overlay and size apply: ok")

        check_hostile_sockets(driver)
        drag(driver, canvas, dx=-10, dy=-4)
        wait_for_still_of_last_input(driver, "a frame after the hostile messages")
        print("hostile sockets closed, server still serving: ok")

        time.sleep(0.5)  # let the last still's acknowledgement settle
        frames = driver.execute_script("return sbLive.frames")
        rendered = driver.execute_script("return sbLive.lastHeader.rendered")
        cpu_before = session_cpu_seconds(server.process.pid)
        time.sleep(2.0)
        cpu = session_cpu_seconds(server.process.pid) - cpu_before
        assert driver.execute_script("return sbLive.frames") == frames, "frames arrived while idle"
        driver.find_element(By.ID, "sparse").click()  # a settings change renders once more: the count goes on from `rendered`
        wait_for(driver, f"sbLive.lastHeader.rendered == {rendered + 1}", what="the frame after idle")
        assert cpu < 0.5, f"the viewer's processes used {cpu:.2f} CPU s in 2 s of idle"
        print(f"idle: ok, 0 frames in 2 s, the viewer's processes {cpu:.2f} CPU s")

        driver.quit()
        driver = None
        code = server.terminate_rank0()
        assert code == 0, f"exit code {code} after SIGTERM to rank 0\n{server.log()}"
        assert "live session ended" in server.log(), server.log()
        print("SIGTERM to rank 0: every rank ended, exit 0")
    except BaseException:
        print(server.log(), file=sys.stderr)
        raise
    finally:
        if driver:
            driver.quit()
        server.kill()


if __name__ == "__main__":
    main()
