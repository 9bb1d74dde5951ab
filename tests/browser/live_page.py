"""Shared by the browser tests and scripts/bench-live: start sortboth-viewer --serve, read
its URL, and open the page in headless Chromium through Selenium."""
import os
import re
import signal
import subprocess
import threading
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service


class LiveServer:
    """sortboth-viewer --serve as a child process (under mpirun when `mpirun` is given)."""

    def __init__(self, command, timeout=180):
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                        start_new_session=True)
        self.lines = []
        self.url = None
        self.rank0_pid = None
        found = threading.Event()

        def read():
            for line in self.process.stdout:
                self.lines.append(line.rstrip("\n"))
                match = re.search(r"live at (http://\S+) \(pid (\d+)\)", line)
                if match:
                    self.url, self.rank0_pid = match.group(1), int(match.group(2))
                    found.set()
            found.set()

        threading.Thread(target=read, daemon=True).start()
        if not found.wait(timeout) or not self.url:
            self.kill()
            raise RuntimeError("the viewer printed no URL:\n" + "\n".join(self.lines))

    def base(self):
        return self.url.split("/?")[0]

    def token_query(self):
        return self.url.split("?", 1)[1]

    def log(self):
        return "\n".join(self.lines)

    def terminate_rank0(self, timeout=60):
        """SIGTERM to rank 0 only, as a user's Ctrl-C there; returns the job's exit code."""
        os.kill(self.rank0_pid, signal.SIGTERM)
        try:
            return self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise

    def kill(self):
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()


def open_browser(width=1400, height=1100):
    options = webdriver.ChromeOptions()
    for flag in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
                 f"--window-size={width},{height}"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def wait_for(driver, script, timeout=120, what="condition"):
    """Polls a JS expression until it is truthy; returns its value."""
    end = time.time() + timeout
    while time.time() < end:
        value = driver.execute_script("return " + script)
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}: {script}")
