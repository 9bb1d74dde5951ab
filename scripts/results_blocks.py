"""The figures README.md and docs/ quote, computed from results/ (scripts/check-docs
checks them, scripts/check-docs --update writes them). A block named results/FILE.md is
that file verbatim (a benchmark script wrote it); any other name is a function below.
Every verdict ("fastest", "within") is computed here, never typed."""
import json
import os


class BlockError(Exception):
    pass


def rows(root, name):
    path = os.path.join(root, "results", name)
    if not os.path.exists(path):
        raise BlockError(f"results/{name} is missing")
    return [json.loads(line) for line in open(path) if line.strip()]


def model(root, network):
    return json.load(open(os.path.join(root, "results", f"model_{network}.json")))


def best_per_mode(runs):
    """The fastest layout of each (network, nodes, mode): sort-both's best K."""
    best = {}
    for r in runs:
        key = (r["network"], r["nodes"], r["mode"])
        if key not in best or r["speedup"] > best[key]["speedup"]:
            best[key] = r
    return best


MODES = ("sort-first", "sort-both", "sort-last")


def fastest(best, network, nodes):
    present = [m for m in MODES if (network, nodes, m) in best]
    return max(present, key=lambda m: best[(network, nodes, m)]["speedup"])


def wins(best, network, mode):
    return [n for n in sorted({k[1] for k in best}) if fastest(best, network, n) == mode]


def listed(numbers):
    words = [str(n) for n in numbers]
    if not words:
        return "no node count"
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def winners(best, network):
    """'sort-first is the fastest at A nodes, sort-both at B' for one network."""
    parts = [(m, wins(best, network, m)) for m in MODES]
    said = [f"{m} {'is the fastest ' if not i else ''}at {listed(n)}{' nodes' if not i else ''}"
            for i, (m, n) in enumerate(p for p in parts if p[1])]
    return ", ".join(said)


def headline(root):
    best = best_per_mode(rows(root, "speedup_1453290.jsonl"))
    sf, sb = best[("2004", 64, "sort-first")], best[("2004", 64, "sort-both")]
    return (f"On a 64-node virtual cluster (MODELLED, 2004 network) on a 1.45M-triangle molecule, sort-first\n"
            f"reaches a speedup of {sf['speedup']:.1f} over one node and sort-both {sb['speedup']:.1f} ({sb['layout']}):\n"
            f"{winners(best, '2004')}\n"
            f"([docs/results.md](docs/results.md), from `results/speedup_1453290.jsonl` by `scripts/make-results`).\n")


def speedup_summary(root):
    runs = rows(root, "speedup_1453290.jsonl")
    best = best_per_mode(runs)
    frames = sorted({r["frames"] for r in runs})
    md = [f"MODELLED, from `results/speedup_1453290.jsonl` (`scripts/make-results`, {listed(frames)} timed orbit frames",
          "per configuration, each after 2 coherent warm-up frames). Speedup over server time, sort-first /",
          "sort-both (best K) / sort-last, the fastest in bold:", "",
          "| network | 16 nodes | 32 nodes | 64 nodes |", "|---|---|---|---|"]
    for net in ("2004", "modern"):
        cells = []
        for n in (16, 32, 64):
            win = fastest(best, net, n)
            cells.append(" / ".join(f"**{best[(net, n, m)]['speedup']:.1f}**" if m == win else f"{best[(net, n, m)]['speedup']:.1f}"
                                    for m in MODES))
        md.append(f"| {net} | " + " | ".join(cells) + " |")
    md.append("")
    for t in (1453290, 681160):
        b = best_per_mode(rows(root, f"speedup_{t}.jsonl"))
        for net in ("2004", "modern"):
            md.append(f"- {t:,} triangles, {net}: {winners(b, net)}.")
    whole = best_per_mode(rows(root, "speedup_1453290_pieces1.jsonl"))
    for net in ("2004", "modern"):
        sf, sb = whole[(net, 64, "sort-first")], whole[(net, 64, "sort-both")]
        md.append(f"- With the dissertation's whole-group accounting (`--cost-cells off --pieces 1`, "
                  f"`results/speedup_1453290_pieces1.jsonl`), {net}: sort-both is the fastest at "
                  f"{listed(wins(whole, net, 'sort-both'))} nodes; at 64, sort-first {sf['speedup']:.1f}x, sort-both {sb['speedup']:.1f}x.")
    md.append(f"- Sort-last at 64 nodes: {best[('2004', 64, 'sort-last')]['speedup']:.1f}x (2004) and "
              f"{best[('modern', 64, 'sort-last')]['speedup']:.1f}x (modern); the dissertation has 11.0.")
    return "\n".join(md) + "\n"


def why_sort_both(root):
    runs = [r for r in rows(root, "speedup_1453290.jsonl") if r["network"] == "2004" and r["nodes"] == 64]
    by_layout = {r["layout"]: r for r in runs}
    md = ["1.45M triangles, 64 nodes, 2004 (MODELLED; `results/speedup_1453290.jsonl`, `scripts/make-results`):", "",
          "| layout | triangles drawn (x frame) | render ms, all nodes | mean / slowest node ms | redistribution ms | server ms |",
          "|---|---|---|---|---|---|"]
    for mode, layout in (("sort-first", "64x1"), ("sort-both", "32x2"), ("sort-both", "16x4"), ("sort-last", "1x64")):
        r = by_layout[layout]
        md.append(f"| {mode} {layout} | {r['triangles_drawn'] / 1e6:.2f}M ({r['triangles_drawn'] / r['triangles']:.2f}x) | "
                  f"{r['render_ms_sum']:.0f} | {r['render_ms_sum'] / r['nodes']:.2f} / {r['render_ms_max']:.2f} | "
                  f"{r['redistribution_ms']:.2f} | {r['server_ms']:.2f} |")
    e = {net: model(root, net)["ms_per_extra_triangle"] / model(root, net)["ms_per_triangle"] for net in ("2004", "modern")}
    single = sorted(r["single_node_ms"] for r in runs)[len(runs) // 2]
    md += ["", f"The calibrated model's e, the cost of a triangle beyond the node's share against one of its own, is "
               f"{e['2004']:.2f} (2004) and {e['modern']:.2f} (modern) in this run (`results/model_2004.json`, "
               f"`results/model_modern.json`). The single-node reference renders took {single:.0f} ms (median), so the "
               f"dissertation's 43.2x would be {single / 43.2:.1f} ms of server time."]
    return "\n".join(md) + "\n"


def plan_rows(root, network):
    return [r for r in rows(root, f"plan_{network}.jsonl") if r.get("virtual_ms")]


def model_planner(root):
    md = []
    for net in ("2004", "modern"):
        plan = plan_rows(root, net)
        errors = [abs(r["model_ms"] - r["virtual_ms"]) / r["virtual_ms"] for r in plan]
        planned = min(plan, key=lambda r: r["model_ms"])
        best = min(plan, key=lambda r: r["virtual_ms"])
        regret = planned["virtual_ms"] / best["virtual_ms"] - 1
        md.append(f"- {net}: the model is within {100 * max(errors):.1f} % of the virtual cluster at every K "
                  f"({'within' if max(errors) <= 0.25 else 'outside'} the 25 % target); the planner picks "
                  f"K = {planned['clusters']}, the virtual cluster's best is K = {best['clusters']}: {100 * regret:.1f} % slower "
                  f"(`results/plan_{net}.jsonl`).")
    het = rows(root, "heterogeneous.jsonl")
    cost = max(r.get("imbalance_cost", 0) for r in het if r["mode"] != "sort-last")
    render = max(r["imbalance_render"] for r in het)
    md.append(f"- Heterogeneous nodes (1:1:2:4, `results/heterogeneous.jsonl`): estimated cost per capability within "
              f"{100 * cost:.1f} %, measured render time per capability within {100 * render:.1f} %.")
    lay = rows(root, "layouts.jsonl")

    def mb(mode, layout=None):
        return next(x for x in lay if x["mode"] == mode and (layout is None or x["layout"] == layout))["pixel_bytes"] / 1e6

    md.append(f"- Fig. 6.10's bytes per frame (`results/layouts.jsonl`): {mb('sort-first'):.1f} / {mb('sort-last-depth'):.0f} / "
              f"{mb('sort-both-depth', '8x4'):.0f} / {mb('sort-both', '8x4'):.1f} MB against the dissertation's 3.1 / 200 / 25 / 12.5.")
    return "\n".join(md) + "\n"


def model_terms(root):
    m = {net: model(root, net) for net in ("2004", "modern")}
    return ("The last fit (`results/model_2004.json`, `results/model_modern.json`): "
            f"e = {m['2004']['ms_per_extra_triangle'] / m['2004']['ms_per_triangle']:.2f} / "
            f"{m['modern']['ms_per_extra_triangle'] / m['modern']['ms_per_triangle']:.2f}, "
            f"tau = {m['2004']['per_peer_ms']:.2f} / {m['modern']['per_peer_ms']:.2f} ms per peer, "
            f"sigma = {m['2004']['byte_fraction']:.3f} / {m['modern']['byte_fraction']:.3f} with `--sparse`, "
            f"z = {m['2004']['slab_overlap']:.3f} / {m['modern']['slab_overlap']:.3f}, "
            f"beta = {m['2004']['render_imbalance']:.2f} / {m['modern']['render_imbalance']:.2f} "
            f"(slabs {m['2004']['slab_imbalance']:.2f} / {m['modern']['slab_imbalance']:.2f}) "
            "under 2004 / modern.\n")


def composite_runs(root, ranks, alpha):
    """Best schedule per (mode, coverage) of scripts/bench-composite-mpi's table."""
    suffix = "" if alpha == 255 else f"_alpha{alpha}"
    path = os.path.join(root, "results", f"composite_mpi_{ranks}{suffix}.txt")
    if not os.path.exists(path):
        raise BlockError(f"results/composite_mpi_{ranks}{suffix}.txt is missing")
    best = {}
    for line in open(path):
        words = line.split()
        if len(words) != 6 or words[1] not in ("over", "depth"):
            continue
        key = (words[1], float(words[2]))
        ms = float(words[4])
        if key not in best or ms < best[key][0]:
            best[key] = (ms, words[0] + (", sparse" if words[3] == "yes" else ""))
    return best


def icet_comparison(root):
    icet = json.load(open(os.path.join(root, "results", "icet_baseline.json")))
    md = ["Best schedule per case, median ms at rank 0 (`results/composite_mpi_*.txt`, "
          "`scripts/bench-composite-mpi` and `ALPHA=128 scripts/bench-composite-mpi`); IceT from "
          "`results/icet_baseline.json` (how it was measured is recorded there):", "",
          "| ranks | mode | coverage | IceT α=255 | sortboth α=255 | IceT / sortboth | IceT α=128 | sortboth α=128 | IceT / sortboth |",
          "|---|---|---|---|---|---|---|---|---|"]
    ratios = []
    for case in icet["cases"]:
        cells = [str(case["ranks"]), case["mode"], f"{case['coverage']:.1f}"]
        for alpha in (255, 128):
            ours = composite_runs(root, case["ranks"], alpha).get((case["mode"], case["coverage"]))
            theirs = case.get(f"alpha{alpha}_ms")
            cells += [f"{theirs:.2f}" if theirs else "–", f"{ours[0]:.2f} ({ours[1]})" if ours else "–"]
            if ours and theirs:
                ratios.append((theirs / ours[0], f"{case['ranks']} ranks, {case['mode']}, {case['coverage']:.1f}, α={alpha}"))
                cells.append(f"{theirs / ours[0]:.2f}")
            else:
                cells.append("–")
        md.append("| " + " | ".join(cells) + " |")
    worst = min(ratios)
    md += ["", f"sortboth is {worst[0]:.2f}x IceT or faster in every case (the least: {worst[1]}); the 1.5x target of issue 19 is "
               f"{'met' if worst[0] >= 1.5 else 'not met'} in this run."]
    return "\n".join(md) + "\n"


def viewer_rows(root, name):
    path = os.path.join(root, "results", name)
    if not os.path.exists(path):
        raise BlockError(f"results/{name} is missing (scripts/bench-viewer writes it)")
    out = {}
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 3 and cells[1].replace(".", "").isdigit():
            out[cells[0]] = (float(cells[1]), float(cells[2]))
    return out


def paraview_comparison(root):
    pv = json.load(open(os.path.join(root, "results", "paraview_1aon.json")))
    runs = viewer_rows(root, "viewer_1aon_ico.md")
    lo, hi = pv["ms_per_frame_min"], pv["ms_per_frame_max"]
    md = [f"ParaView 5.11 on the same file, size and orbit: {lo}-{hi} ms per frame, a {pv['first_frame_s_min']}-"
          f"{pv['first_frame_s_max']} s first frame (`results/paraview_1aon.json`, measured for issue 6; how is recorded "
          "there). Against this run's medians (`results/viewer_1aon_ico.md`):", ""]
    for mode in ("single process", "sort-first", "sort-both", "sort-last"):
        mine = [ms for label, (ms, _) in runs.items() if label.startswith(mode)]
        if mine:
            ours = f"{min(mine):.0f} ms" if len(mine) == 1 else f"{min(mine):.0f}-{max(mine):.0f} ms"
            md.append(f"- {mode}: {min(lo / m for m in mine):.1f}-{max(hi / m for m in mine):.1f}x faster per frame "
                      f"({ours}).")
    return "\n".join(md) + "\n"


def display_links(root):
    """What the measured tile bytes would take on the presets' display links."""
    path = os.path.join(root, "results", "end_to_end_1aon_ico.md")
    if not os.path.exists(path):
        raise BlockError("results/end_to_end_1aon_ico.md is missing (scripts/bench-end-to-end writes it)")
    sizes = {}
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[0] in ("none", "lz4", "zstd"):
            sizes[cells[0]] = (float(cells[1].replace(",", "")), float(cells[3]), float(cells[4]))
    md = ["On the presets' links to the display (arithmetic on the bytes above: bytes x 8 / rate, plus the heads' encode "
          "and rank 0's decode):", "", "| display compression | at 100 Mbit/s (2004) ms | at 1 Gbit/s (modern) ms |", "|---|---|---|"]
    for codec, (nbytes, encode, decode) in sizes.items():
        cost = encode / 2 + decode  # two heads encode in parallel
        md.append(f"| {codec} | {nbytes * 8 / 1e8 * 1e3 + cost:.1f} | {nbytes * 8 / 1e9 * 1e3 + cost:.1f} |")
    return "\n".join(md) + "\n"


COMPUTED = {"headline": headline, "speedup-summary": speedup_summary, "why-sort-both": why_sort_both,
            "model-planner": model_planner, "model-terms": model_terms, "icet-comparison": icet_comparison,
            "paraview-comparison": paraview_comparison, "display-links": display_links}


def render(root, name):
    """The text of block NAME as results/ gives it now."""
    if name.startswith("results/"):
        path = os.path.join(root, name)
        if not os.path.exists(path):
            raise BlockError(f"{name} is missing")
        text = open(path).read()
        return text if text.endswith("\n") else text + "\n"
    if name not in COMPUTED:
        raise BlockError(f"no generator named '{name}' (known: {', '.join(sorted(COMPUTED))}, or a results/*.md file)")
    try:
        return COMPUTED[name](root)
    except OSError as e:
        raise BlockError(f"cannot read {e.filename}: {e.strerror}")
    except (KeyError, StopIteration, ValueError) as e:
        raise BlockError(f"results/ lacks what it needs: {e!r}")
