"""The service path of docs/PERFORMANCE.md (performance_report.py's steps
`service` and `profile`): a real locus-server on loopback (RocksDB store in a
temp dir, default flags) fed a simulated walk by the real locus-bridge, then
locus-load's foothold mix with 64 callers, closed loop (the most maps/s) and
open loop at 1,500/s (p50, p99), each run's server CPU (utime + stime of
/proc/PID/stat) and locus-load's own (its rusage); and perf profiles of the
foothold solver bench and of the server under that load."""

import json
import os
import re
import statistics
import subprocess
import sys
import time

TICKS = os.sysconf("SC_CLK_TCK")
CONCURRENCY = 64
FIXED_RATE = 1500
UNSHED_CONCURRENCY = 4  # few enough that admission refuses none: the CPU of a map alone
WALK_STEPS = 25  # the foothold benches' walk: obstacle course, 2 cm noise, seed 5


def cpu_seconds(pid):
    """utime + stime of a process, seconds (its threads included)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def program(build, *parts):
    return os.path.join(build, *parts)


class Server:
    """locus-server on 127.0.0.1, port 0, RocksDB in `work`, fed the walk."""

    def __init__(self, build, work, map_nice):
        self.build, self.work = build, work
        os.makedirs(work, exist_ok=True)
        port_file = os.path.join(work, "server.port")
        self.log = open(os.path.join(work, "server.log"), "w")
        self.process = subprocess.Popen(
            [program(build, "server", "locus-server"), "--listen", "127.0.0.1:0",
             "--store", "rocksdb:" + os.path.join(work, "store"), "--port_file", port_file,
             "--map_nice", str(map_nice)],
            stdout=self.log, stderr=self.log)
        deadline = time.time() + 60
        while not (os.path.exists(port_file) and open(port_file).read().strip()):
            if self.process.poll() is not None or time.time() > deadline:
                self.stop()
                sys.exit(f"locus-server did not listen (see {self.log.name})")
            time.sleep(0.05)
        self.address = "127.0.0.1:" + open(port_file).read().strip()
        subprocess.run([program(build, "sensor_bridge", "bridge", "locus-bridge"), "--server",
                        self.address, "--source", "sim", "--scenario", "obstacle-course",
                        "--steps", str(WALK_STEPS), "--noise-m", "0.02", "--seed", "5",
                        "--quiet"], check=True, stdout=self.log, stderr=self.log, timeout=600)

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            self.process.wait(timeout=30)
        self.log.close()


def load_command(build, address, duration_s, rate, json_path, seed, concurrency=CONCURRENCY):
    command = [program(build, "client", "load", "locus-load"), "--server", address,
               "--concurrency", str(concurrency), "--duration_s", str(duration_s),
               "--mix", "foothold", "--seed", str(seed), "--json", json_path]
    if rate:
        command += ["--rate", str(rate)]
    return command


def run_load(build, server, duration_s, rate, work, name, seed, concurrency=CONCURRENCY):
    """One locus-load run: its report, the server's and its own CPU seconds."""
    out = os.path.join(work, f"load-{name}.json")
    command = load_command(build, server.address, duration_s, rate, out, seed, concurrency)
    before = cpu_seconds(server.process.pid)
    started = time.time()
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    wall = time.time() - started
    server_cpu = cpu_seconds(server.process.pid) - before
    if child.returncode != 0:
        sys.exit(f"{' '.join(command)} failed ({child.returncode}): {child.stderr.read()}")
    with open(out) as f:
        report = json.load(f)
    count = max(report["count"], 1)
    ok = report["status"].get("OK", 0)
    return {"maps_s": report["qps"] * ok / count, "qps": report["qps"], "count": count,
            "ok": ok, "status": report["status"], "p50": report["latency_ms"]["p50"],
            "p99": report["latency_ms"]["p99"], "max": report["latency_ms"]["max"],
            "server_ms_per_map": 1000 * server_cpu / count,
            "server_ms_per_ok": 1000 * server_cpu / max(ok, 1),
            "load_ms_per_map": 1000 * (usage.ru_utime + usage.ru_stime) / count,
            "server_cpu_s": server_cpu, "wall_s": wall, "loadavg": os.getloadavg()[0]}


def spread(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values),
            "n": len(values)}


def measure_at(build, work, quick, map_nice, runs):
    """Closed-loop maximum and fixed-rate latency runs on a fresh server."""
    duration = 8 if quick else 10
    server = Server(build, os.path.join(work, f"service-nice{map_nice}"), map_nice)
    try:
        run_load(build, server, 3, 0, work, "warmup", 99)  # the cache warm, not measured
        closed = [run_load(build, server, duration, 0, work, f"closed{i}", i + 1)
                  for i in range(runs)]
        unshed = [run_load(build, server, duration, 0, work, f"unshed{i}", i + 1,
                           UNSHED_CONCURRENCY) for i in range(runs if map_nice == 0 else 0)]
        fixed = [run_load(build, server, duration, FIXED_RATE, work, f"fixed{i}", i + 1)
                 for i in range(runs)]
    finally:
        server.stop()
    keys = ("maps_s", "p50", "p99", "server_ms_per_map", "server_ms_per_ok", "load_ms_per_map",
            "loadavg")
    return {"closed": closed, "fixed": fixed, "unshed": unshed, "runs": runs,
            "duration_s": duration,
            "unshed_summary": {k: spread([r[k] for r in unshed]) for k in keys} if unshed else {},
            "closed_summary": {k: spread([r[k] for r in closed]) for k in keys},
            "fixed_summary": {k: spread([r[k] for r in fixed]) for k in keys}}


def measure(build, work, quick):
    """The service path with the map threads at the other agents' priority
    (--map_nice 0: the figures of the server's own speed) and at the
    server's default (--map_nice 19: under other load they get the CPU that
    is left), the first repeated."""
    duration = 8 if quick else 10
    return {"nice0": measure_at(build, work, quick, 0, 1 if quick else 3),
            "nice19": measure_at(build, work, quick, 19, 1),
            "cmd_closed": f"build/client/load/locus-load --server ADDR --concurrency {CONCURRENCY} "
                          f"--duration_s {duration} --mix foothold --seed N --json closed.json",
            "cmd_unshed": f"build/client/load/locus-load --server ADDR --concurrency "
                          f"{UNSHED_CONCURRENCY} --duration_s {duration} --mix foothold --seed N "
                          f"--json unshed.json",
            "cmd_fixed": f"build/client/load/locus-load --server ADDR --concurrency "
                         f"{CONCURRENCY} --duration_s {duration} --rate {FIXED_RATE} "
                         f"--mix foothold --seed N --json fixed.json",
            "cmd_server": "build/server/locus-server --listen 127.0.0.1:0 --store rocksdb:DIR "
                          "--port_file F --map_nice 0 (and 19, the default)",
            "cmd_bridge": f"build/sensor_bridge/bridge/locus-bridge --server ADDR --source sim "
                          f"--scenario obstacle-course --steps {WALK_STEPS} --noise-m 0.02 "
                          f"--seed 5 --quiet"}


# perf report --children --sort symbol lines: "  42.10%   3.20%  [.] symbol"
# (perf 6 adds IPC columns, "-  -" without LBR data).
REPORT_LINE = re.compile(r"^\s+([\d.]+)%\s+([\d.]+)%\s+\[[.k]\]\s+(.+?)(?:\s+-\s+-)?\s*$")


def perf_summary(data, top):
    """(symbol, inclusive %, self %) of the `top` symbols by self time."""
    report = subprocess.run(
        ["perf", "report", "-i", data, "--children", "--sort", "symbol", "--stdio",
         "-g", "none", "--percent-limit", "0.5"], capture_output=True, text=True, timeout=600)
    rows = []
    for line in report.stdout.splitlines():
        match = REPORT_LINE.match(line)
        if match:
            rows.append((match.group(3).strip(), float(match.group(1)), float(match.group(2))))
    rows.sort(key=lambda row: -row[2])
    return rows[:top]


def perf_record(command, data, timeout):
    return subprocess.run(["perf", "record", "-F", "499", "--call-graph", "dwarf,16384",
                           "-o", data, "--"] + command, capture_output=True, text=True,
                          timeout=timeout)


def profile(build, work, quick):
    """perf record of the solver bench, and of the server under locus-load."""
    seconds = 1 if quick else 2
    solver_data = os.path.join(work, "solver.perf")
    solver = [os.path.join(build, "tests", "bench", "locus_foothold_solver_bench"),
              f"--benchmark_min_time={seconds}"]
    run = perf_record(solver, solver_data, 900)
    if run.returncode != 0:
        return {"error": f"perf record failed: {run.stderr[-2000:]}"}
    result = {"solver": perf_summary(solver_data, 14),
              "cmd_solver": "perf record -F 499 --call-graph dwarf,16384 -o solver.perf -- "
                            f"build/tests/bench/locus_foothold_solver_bench "
                            f"--benchmark_min_time={seconds}",
              "cmd_report": "perf report -i FILE --children --sort symbol --stdio -g none"}
    server = Server(build, os.path.join(work, "profile"), 0)
    try:
        duration = 6 if quick else 10
        out = os.path.join(work, "load-profile.json")
        load = subprocess.Popen(load_command(build, server.address, duration + 4, 0, out, 7),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(2)
        server_data = os.path.join(work, "server.perf")
        subprocess.run(["perf", "record", "-F", "499", "--call-graph", "dwarf,16384", "-o",
                        server_data, "-p", str(server.process.pid), "--", "sleep",
                        str(duration)], capture_output=True, timeout=duration + 120)
        load.wait(timeout=120)
        result["server"] = perf_summary(server_data, 16)
        result["cmd_server"] = (f"perf record -F 499 --call-graph dwarf,16384 -p SERVER_PID -- "
                                f"sleep {duration}   (while locus-load --concurrency "
                                f"{CONCURRENCY} --mix foothold runs)")
    finally:
        server.stop()
    return result
