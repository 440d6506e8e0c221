"""The rest of docs/PERFORMANCE.md's generated part (performance_report.py):
the site map beside the Kalman baseline and the paper's Sparc 2 figures,
the service path against its targets and the machine's bound, the profiles,
the printing benches' output, and every command; render() puts it all
together with performance_tables' sections."""

import os

from performance_tables import (FOOTHOLD_CELLS, PAPER_MS_PER_POINT, find, section_cells,
                                section_machine, section_seen, section_solver,
                                section_stored, stats_of, table, verdict)

SITE_CELLS = 160_000


def section_site(results):
    step = results["steps"]["site"]
    cpu, wall = stats_of(step["runs"]), stats_of(step["runs"], "real_time")
    rows = []
    for name in sorted(cpu):
        label = name.replace("BM_SiteMap", "").replace("/process_time", "").replace(
            "/real_time", "").replace("/repeats:5", "")
        rows.append((label, wall[name].text(1), cpu[name].text(1),
                     f"{1000 * cpu[name].median / SITE_CELLS:.2f}"))
    locus = find(wall, r"BM_SiteMapLocus/fused/2/8/")
    kalman = find(cpu, r"KalmanBaseline")
    results["site_kalman_ms"] = kalman.median if kalman else None
    results["site_locus_cpu_ms"] = find(cpu, r"BM_SiteMapLocus/newest/2/8/")
    note = ""
    if locus:
        word = verdict(results, "fused site map, wall, 2 threads (settle 8)", "<= 500 ms",
                       f"{locus.median:.0f} ms", locus.median <= 500)
        note = (f"Target (issue 12): fused site map at most 500 ms wall on 2 threads: "
                f"{locus.median:.0f} ms with settle 8, {word} (wall on a shared machine: read "
                "the CPU column beside it).")
    return "\n".join([
        "### Composite site map and the Kalman baseline", "",
        f"`{step['cmd']}`: 20 m x 20 m at 5 cm ({SITE_CELLS:,} cells) from a 100-frame walk, "
        "noise 10 cm; arguments are /threads/settle_views. Wall and CPU ms, median "
        "(+- stddev, 5 repetitions).", "",
        table(["method", "wall ms", "CPU ms", "CPU us/cell"], rows), "", note, "",
        "The bench's closing table (scored against the simulator's truth):", "",
        "```", step.get("table", ""), "```"])


def section_paper(results):
    steps = results["steps"]
    rows = [("the paper (Sparc 2): elevation map construction", f"{PAPER_MS_PER_POINT:.0f} ms",
             "20-30 s of mapping per step for ~1,700 points, 5-28 subimages examined "
             "(1 s acquisition, ~10 s image processing and storage)")]
    solver = results.get("solver_ms")
    if solver:
        rows.append(("Locus solver, foothold map, 1 thread (CPU)",
                     f"{1000 * solver / FOOTHOLD_CELLS:.2f} us",
                     f"{solver:.3f} ms per 1,600-cell map: "
                     f"{PAPER_MS_PER_POINT * FOOTHOLD_CELLS / solver:,.0f}x the paper's rate"))
    service = steps.get("service", {}).get("nice0", {}).get("unshed_summary")
    if service:
        ms = service["server_ms_per_ok"]["median"]
        rows.append(("locus-server, whole GetElevationMap request, none shed (CPU)",
                     f"{1000 * ms / FOOTHOLD_CELLS:.2f} us", f"{ms:.3f} ms server CPU per OK map"))
    pre = find(stats_of(steps["preprocess"]["runs"]), "Preprocess") if "preprocess" in steps \
        else None
    if pre:
        rows.append(("preprocessing one 256 x 256 frame (the paper's image processing)",
                     f"{pre.median:.2f} ms a frame", "against ~10 s on the Sparc 2"))
    locus = results.get("site_locus_cpu_ms")
    if locus:
        rows.append(("Locus newest site map, 2 threads, settle 8 (CPU)",
                     f"{1000 * locus.median / SITE_CELLS:.2f} us", f"{locus.median:.0f} ms CPU"))
    kalman = results.get("site_kalman_ms")
    if kalman:
        rows.append(("Kalman baseline site map, 1 thread (CPU)",
                     f"{1000 * kalman / SITE_CELLS:.2f} us", f"{kalman:.0f} ms CPU"))
    return "\n".join(["### Beside the paper and the Kalman baseline", "",
                      table(["what", "per point (cell)", "notes"], rows)])


def summary_cell(summary, key, digits=2):
    s = summary[key]
    if s["n"] == 1:
        return f"{s['median']:.{digits}f}"
    return f"{s['median']:.{digits}f} ({s['min']:.{digits}f}-{s['max']:.{digits}f})"


def service_rows(arm, label):
    rows = []
    arms = [(f"closed loop, 64 callers, {label}", arm["closed_summary"]),
            (f"open loop at 1,500/s, 64 in flight, {label}", arm["fixed_summary"])]
    if arm.get("unshed_summary"):
        arms.append((f"closed loop, 4 callers (none shed), {label}", arm["unshed_summary"]))
    for name, summary in arms:
        rows.append((name, summary_cell(summary, "maps_s", 0), summary_cell(summary, "p50"),
                     summary_cell(summary, "p99"), summary_cell(summary, "server_ms_per_map", 3),
                     summary_cell(summary, "server_ms_per_ok", 3),
                     summary_cell(summary, "load_ms_per_map", 3),
                     summary_cell(summary, "loadavg", 1)))
    return rows


def statuses_of(arm):
    statuses = {}
    for run in arm["closed"] + arm["fixed"] + arm.get("unshed", []):
        for code, n in run["status"].items():
            statuses[code] = statuses.get(code, 0) + n
    return statuses


def section_service(results):
    step = results["steps"]["service"]
    arm = step["nice0"]
    closed, fixed = arm["closed_summary"], arm["fixed_summary"]
    nproc = results["machine"]["nproc"]
    unshed = arm["unshed_summary"]
    server_ms = unshed["server_ms_per_ok"]["median"]
    load_ms = unshed["load_ms_per_map"]["median"]
    shed_ms = closed["server_ms_per_ok"]["median"]
    bound = 1000 * nproc / server_ms
    shared = 1000 * nproc / (server_ms + load_ms)
    maps = closed["maps_s"]["median"]
    p50, p99 = fixed["p50"]["median"], fixed["p99"]["median"]
    rate = fixed["maps_s"]["median"]
    targets = [("foothold maps/s, 64 concurrent callers, closed loop", ">= 3,000",
                f"{maps:,.0f}", maps >= 3000),
               ("p50 at a fixed 1,500/s", "<= 1 ms",
                f"{p50:.2f} ms (OK answers at {rate:,.0f}/s)", p50 <= 1 and rate >= 1400),
               ("p99 at a fixed 1,500/s", "<= 5 ms", f"{p99:.2f} ms", p99 <= 5 and rate >= 1400)]
    targets = [(what, target, measured, verdict(results, what, target, measured, met))
               for what, target, measured, met in targets]
    return "\n".join([
        "### The service path: locus-load against a real locus-server on loopback", "",
        f"`{step['cmd_server']}`, fed by `{step['cmd_bridge']}`, then (after a 3 s warm-up "
        f"run) runs of each ({arm['runs']}): `{step['cmd_closed']}`, `{step['cmd_fixed']}` "
        f"and `{step['cmd_unshed']}`. "
        "Median (min-max) over the runs. maps/s counts the OK answers; p50/p99 are over "
        "every answer (refusals included); server CPU = utime + stime of /proc/PID/stat "
        "over the run, divided by the answers (any code) and by the OK maps; load CPU = "
        "locus-load's rusage per answer. Server, load generator and the other agents share "
        "the same cores. The map threads run at `--map_nice 0`, the other agents' priority, "
        "for the server's own speed; at the default `--map_nice 19` (one run each, last "
        "rows) they get only what the other agents leave.", "",
        table(["run", "maps/s (OK)", "p50 ms", "p99 ms", "server CPU ms/answer",
               "server CPU ms/OK map", "load CPU ms/answer", "load avg"],
              service_rows(arm, "map_nice 0") + service_rows(step["nice19"], "map_nice 19")),
        "",
        f"Status codes, map_nice 0 runs: {statuses_of(arm)}; map_nice 19 runs: "
        f"{statuses_of(step['nice19'])}.", "",
        f"**The machine's bound**: {nproc} cores / {server_ms:.3f} ms of server CPU per map "
        f"(4 callers, none shed) = **{bound:,.0f} maps/s**; the measured {maps:,.0f} maps/s "
        f"with 64 callers is **{maps / bound:.2f}** of it. With the load generator's "
        f"{load_ms:.3f} ms per map on the same cores the bound is {shared:,.0f} maps/s "
        f"({maps / shared:.2f} of it reached). With 64 callers the server spends "
        f"{shed_ms:.3f} ms of CPU per OK map, refusals included; the other agents' load "
        "takes the rest of the cores.", "",
        table(["target (issue 12)", "target", "measured (map_nice 0)", ""], targets)])


def section_profile(results):
    step = results["steps"]["profile"]
    if "error" in step:
        return "### Profiles\n\n" + step["error"]
    parts = ["### Profiles (perf)", "",
             f"`{step['cmd_solver']}`, then `{step['cmd_report']}`; and "
             f"`{step['cmd_server']}`. The top symbols by self time, with their inclusive "
             "share (children), in % of the samples (the solver bench's includes its set-up: "
             "simulating and preprocessing the 25 frames).", ""]
    for key, title in (("solver", "locus_foothold_solver_bench"),
                       ("server", "locus-server under locus-load, 64 callers")):
        rows = [(f"`{symbol[:90]}`", f"{self_share:.1f}", f"{children:.1f}")
                for symbol, children, self_share in step.get(key, [])]
        parts += [f"**{title}**", "", table(["symbol", "self %", "inclusive %"], rows), ""]
    return "\n".join(parts)


def section_printed(results):
    parts = ["### The printing benches (their output as it came)", ""]
    for key, title in (("budget", "Foothold maps over one spot stored many times"),
                       ("ingest", "Ingest through gRPC into RocksDB"),
                       ("fairness", "Ingest latency under map load")):
        step = results["steps"].get(key)
        if step:
            parts += [f"**{title}**: `{step['cmd']}`", "", "```", step["stdout"].strip(), "```",
                      ""]
    subimage = results["steps"].get("subimage")
    if subimage:
        rows = [(name, s.text(4)) for name, s in sorted(stats_of(subimage["runs"]).items())]
        parts += [f"**Subimage query**: `{subimage['cmd']}` (CPU ms)", "",
                  table(["benchmark", "CPU ms"], rows), ""]
    return "\n".join(parts)


def section_targets(results):
    return "\n".join(["### Issue 12's speed targets at a glance", "",
                      table(["target", "wanted", "measured", ""], results.get("targets", []))])


def render(results, docs):
    steps = results["steps"]
    sections = []
    if "solver" in steps or "foothold" in steps:
        sections.append(section_solver(results))
    if "scaling" in steps:
        sections += [section_cells(results, docs), section_seen(results, docs)]
    if "store" in steps:
        sections.append(section_stored(results, docs))
    if "site" in steps:
        sections.append(section_site(results))
    sections.append(section_paper(results))
    if "service" in steps:
        sections.append(section_service(results))
    if "profile" in steps:
        sections.append(section_profile(results))
    sections.append(section_printed(results))
    return "\n\n".join([section_machine(results), section_targets(results)] + sections)
