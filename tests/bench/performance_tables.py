"""Markdown tables and PNG plots of performance_report.py's results: the
generated part of docs/PERFORMANCE.md. Every time is a median over the
repetitions with its spread (min-max of the repetitions, or +- the standard
deviation where the bench reports aggregates only)."""

import os
import re
import statistics
import sys

UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
PAPER_MS_PER_POINT = 5.0  # Sparc 2, the paper's section 7 (Table 1's text)
FOOTHOLD_CELLS = 1600


class Stat:
    """A median time in ms, its spread and the counters of one benchmark."""

    def __init__(self, times, counters, stddev=None):
        self.median = statistics.median(times) if times else float("nan")
        self.low, self.high = (min(times), max(times)) if times else (float("nan"),) * 2
        self.n = len(times)
        self.stddev = stddev
        self.counters = counters

    def text(self, digits=2):
        if self.n > 1 and self.stddev is None:
            return f"{self.median:.{digits}f} ({self.low:.{digits}f}-{self.high:.{digits}f})"
        if self.stddev is not None:
            return f"{self.median:.{digits}f} (+-{self.stddev:.{digits}f})"
        return f"{self.median:.{digits}f}"


def stats_of(runs, field="cpu_time"):
    """run_name -> Stat, from a Google Benchmark JSON's "benchmarks"."""
    by_name = {}
    for run in runs:
        entry = by_name.setdefault(run["run_name"], {"times": [], "aggregates": {}})
        ms = run[field] * UNIT_MS[run["time_unit"]]
        if run.get("run_type") == "aggregate":
            entry["aggregates"][run["aggregate_name"]] = ms
            if run["aggregate_name"] == "median":
                entry["counters"] = run
        else:
            entry["times"].append(ms)
            entry.setdefault("counters", run)
    out = {}
    for name, entry in by_name.items():
        counters = entry.get("counters", {})
        if entry["times"]:
            out[name] = Stat(entry["times"], counters)
        else:
            stat = Stat([entry["aggregates"].get("median", float("nan"))], counters,
                        entry["aggregates"].get("stddev"))
            stat.n = counters.get("repetitions", 1)
            out[name] = stat
    return out


def find(stats, pattern):
    """The one Stat whose name matches `pattern` (a regex), or None."""
    for name, stat in stats.items():
        if re.search(pattern, name):
            return stat
    return None


def verdict(results, what, target, measured, met):
    """Notes a target's verdict for the summary table; returns its word."""
    word = "met" if met else "**not met**"
    results.setdefault("targets", []).append((what, target, measured, word))
    return word


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    return "\n".join(lines)


def plot(path, title, xlabel, ylabel, series, logx=False, logy=False):
    """series: [(label, xs, medians, lows, highs)]. Returns the file name or ''."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print(f"no matplotlib in {sys.executable}: {os.path.basename(path)} not drawn "
              "(apt-get install python3-matplotlib; run with /usr/bin/python3)", file=sys.stderr)
        return ""
    figure, axes = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    for label, xs, ys, lows, highs in series:
        errors = [[y - lo for y, lo in zip(ys, lows)], [hi - y for y, hi in zip(ys, highs)]]
        axes.errorbar(xs, ys, yerr=errors, marker="o", capsize=3, label=label)
    axes.set_xscale("log" if logx else "linear")
    axes.set_yscale("log" if logy else "linear")
    axes.set_title(title)
    axes.set_xlabel(xlabel)
    axes.set_ylabel(ylabel)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
    return os.path.basename(path)


def low_high(stat):
    if stat.stddev is not None:
        return stat.median - stat.stddev, stat.median + stat.stddev
    return stat.low, stat.high


def series_of(label, points):
    """points: [(x, Stat)] without the missing ones."""
    points = [(x, s) for x, s in points if s is not None]
    return (label, [x for x, _ in points], [s.median for _, s in points],
            [low_high(s)[0] for _, s in points], [low_high(s)[1] for _, s in points])


def section_machine(results):
    m = results["machine"]
    steps = results["steps"]
    rows = [(name, f"{step.get('wall_s', 0):.0f}", step.get("load", "n/a"))
            for name, step in steps.items()]
    return "\n".join([
        "### The machine and the run",
        "",
        f"- `nproc`: **{m['nproc']}**; CPU (`/proc/cpuinfo` model name): **{m['model']}**; "
        f"{m['mem_gb']:.1f} GB RAM; Linux {m['kernel']}",
        f"- commit {m['commit']}; run {m['date']}; "
        f"{'`--quick`' if results['quick'] else 'full'} run, {results['wall_s'] / 60:.1f} min wall",
        "- The machine is shared and noisy: times are **CPU time** of "
        "the process (or of the map's thread) unless a column says wall. The load average "
        "(1 min) sampled every 2 s during each step, median (min-max):",
        "",
        table(["step", "wall s", "load average"], rows)])


def section_solver(results):
    steps = results["steps"]
    lines = ["### Foothold map: the solver alone and over loopback", ""]
    rows = []
    if "solver" in steps:
        s = find(stats_of(steps["solver"]["runs"]), "BM_SolverFoothold")
        word = verdict(results, "foothold solver, median CPU, one core", "<= 0.45 ms",
                       f"{s.median:.3f} ms", s.median <= 0.45)
        rows.append(("solver in-process, 1 thread (CPU)", s.text(3), "0.45 ms median", word,
                     steps["solver"]["cmd"]))
        results["solver_ms"] = s.median
    if "foothold" in steps:
        s = find(stats_of(steps["foothold"]["runs"], "real_time"), "BM_GetElevationMap")
        rows.append(("GetElevationMap over TCP loopback, one caller (wall)", s.text(3), "",
                     "", steps["foothold"]["cmd"]))
    lines.append(table(["1 m^2 at 2.5 cm (1,600 cells), 25 frames, newest", "ms",
                        "target (issue 12)", "", "command"], rows))
    return "\n".join(lines)


def section_cells(results, docs):
    stats = stats_of(results["steps"]["scaling"]["runs"])
    cells = (100, 1000, 10000, 100000, 1000000)
    rows, newest, fused = [], [], []
    for n in cells:
        a = find(stats, rf"BM_MapByCells/cells:{n}/fused:0/")
        b = find(stats, rf"BM_MapByCells/cells:{n}/fused:1/")
        newest.append((n, a))
        fused.append((n, b))
        if a is None:
            continue
        c = a.counters
        rows.append((f"{c.get('cells', n):,.0f}", f"{c.get('cells_known', 0):,.0f}",
                     f"{c.get('cells_occluded', 0):,.0f}", f"{c.get('cells_unknown', 0):,.0f}",
                     f"{c.get('used', 0):.0f}", a.text(3),
                     f"{1000 * a.median / c.get('cells', n):.2f}",
                     f"{1000 * a.median / max(c.get('cells_known', 0) + c.get('cells_occluded', 0), 1):.2f}",
                     b.text(3) if b else "", f"{b.counters.get('used', 0):.0f}" if b else ""))
    png = plot(os.path.join(docs, "performance_cells.png"),
               "Server compute per map vs cells (2.5 cm, 25-frame walk)", "cells",
               "CPU ms per map", [series_of("newest", newest), series_of("fused", fused)],
               logx=True, logy=True)
    return "\n".join([
        "### Server compute time against cells (100 to 1,000,000)", "",
        f"`{results['steps']['scaling']['cmd']}` (`BM_MapByCells`): the map job as a map "
        "worker runs it, one thread, CPU ms per map; squares at 2.5 cm centred on the "
        "foothold map, over the 25 frames of the foothold walk (the larger squares reach "
        "ground no frame saw: UNKNOWN).", "",
        table(["cells", "KNOWN", "OCCLUDED", "UNKNOWN", "frames used", "newest CPU ms",
               "newest us/cell", "newest us/seen cell", "fused CPU ms", "fused frames used"],
              rows), "",
        f"![CPU per map against cells]({png})" if png else ""])


def section_seen(results, docs):
    stats = stats_of(results["steps"]["scaling"]["runs"])
    seen = (1, 2, 5, 10, 25, 50, 100)
    arms = [("newest, settle 8 (server)", 0, 8), ("newest, every frame", 0, 0),
            ("fused, settle 8 (server)", 1, 8), ("fused, every frame", 1, 0)]
    columns = {arm: [(n, find(stats, rf"BM_MapByFramesSeen/seen:{n}/fused:{f}/settle:{s}/"))
                     for n in seen] for arm, f, s in arms}
    rows = []
    for i, n in enumerate(seen):
        row = [n]
        for arm, _, _ in arms:
            s = columns[arm][i][1]
            row.append(f"{s.text(2)} [{s.counters.get('used', 0):.0f}]" if s else "")
        rows.append(row)
    png = plot(os.path.join(docs, "performance_frames_seen.png"),
               "Server compute per foothold map vs frames that see it", "frames seen",
               "CPU ms per map", [series_of(arm, columns[arm]) for arm, _, _ in arms],
               logx=True, logy=True)
    return "\n".join([
        "### Server compute time against frames seen (1 to 100)", "",
        f"`{results['steps']['scaling']['cmd']}` (`BM_MapByFramesSeen`): a robot standing "
        "still (each frame a fresh draw of 2 cm range noise), the 1 m^2 foothold 2.5 m "
        "ahead at 2.5 cm (1,600 cells), which every frame sees; CPU ms per map [frames "
        "used]. \"settle 8\" is the server's MapBudget (a cell takes no older frame once 8 "
        "said something of it); \"every frame\" turns that off. Under `newest` the map is "
        "settled once every cell is KNOWN, so the first batch of 8 ends it either way.", "",
        table(["frames seen"] + [arm for arm, _, _ in arms], rows), "",
        f"![CPU per map against frames seen]({png})" if png else ""])


def section_stored(results, docs):
    stats = stats_of(results["steps"]["store"]["runs"])
    stored = (25, 200, 2000)
    arms = [("fixed foothold, newest", r"BM_FootholdMapByFramesStored", 0),
            ("fixed foothold, fused", r"BM_FootholdMapByFramesStored", 1),
            ("64 seen positions, newest", r"BM_SeenFootholdMapsByFramesStored", 0),
            ("64 seen positions, fused", r"BM_SeenFootholdMapsByFramesStored", 1)]
    columns = {arm: [(n, find(stats, rf"{bench}/stored:{n}/fused:{f}/pass_over:1"))
                     for n in stored] for arm, bench, f in arms}
    rows = []
    for arm, _, _ in arms:
        points = columns[arm]
        base = points[0][1]
        row = [arm]
        for _, s in points:
            row.append(f"{s.text(3)} x{s.median / base.median:.2f}" if s and base else "")
        last = points[-1][1]
        if base and all(s for _, s in points):
            worst = max(s.median for _, s in points) / base.median
            verdict(results, f"CPU flat in frames stored 25-2,000 ({arm})", "<= x1.2 of 25",
                    f"x{worst:.2f}", worst <= 1.2)
        row.append(f"{last.counters.get('examined', 0):.1f}" if last else "")
        rows.append(row)
    png = plot(os.path.join(docs, "performance_frames_stored.png"),
               "Foothold map CPU vs frames stored over its ground", "frames stored",
               "CPU ms per map", [series_of(arm, columns[arm]) for arm, _, _ in arms],
               logx=True)
    return "\n".join([
        "### Server compute time against frames stored (25 to 2,000)", "",
        f"`{results['steps']['store']['cmd']}`: the foothold walk's 25 frames stored 1, 8 "
        "and 80 times (the newest 25 always the walk itself); CPU ms per map and its ratio "
        "to the 25-frame figure (target: within x1.2).", "",
        table(["map", "25 stored", "200 stored", "2,000 stored", "frames examined at 2,000"],
              rows), "",
        f"![CPU per map against frames stored]({png})" if png else ""])
