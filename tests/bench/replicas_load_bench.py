#!/usr/bin/env python3
"""locus-load against one locus-server replica, then round robin over two,
both over one PostgreSQL + PostGIS database: maps/s, p50/p99 and each
replica's CPU (utime + stime from /proc/PID/stat) over each run.

A measurement, not a test: it prints figures and fails only when a program
does. Everything runs on this machine: a throwaway cluster
(tests/support/postgres_cluster.sh, Unix socket only), the replicas on
loopback ports, the real bridge feeding a simulated walk to replica A.
Two replicas on one machine share its cores, and one replica already runs
a map thread per core (--map_workers 0), so here the gain of the second is
bounded at about 1x: replicas add the cores of their own machines. The
figures to compare under other load are the CPU ones (ms of replica CPU a
map, and how it splits between the replicas).

  replicas_load_bench.py BUILD_DIR [--duration_s 20] [--concurrency 4]
      [--mix foothold] [--steps 30] [--map_nice 0]
"""

import argparse
import resource
import json
import os
import subprocess
import sys
import tempfile
import time

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLUSTER_SCRIPT = os.path.join(SOURCE_DIR, "tests", "support", "postgres_cluster.sh")
PG_BIN = os.environ.get("LOCUS_PG_BIN", "/usr/lib/postgresql/15/bin")
TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    """utime + stime of a process, seconds (its threads included)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def wait_for_port(path, process, timeout=60):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if process.poll() is not None:
            sys.exit(f"a replica exited ({process.returncode}) before it listened")
        if os.path.exists(path) and open(path).read().strip():
            return int(open(path).read().strip())
        time.sleep(0.05)
    sys.exit(f"no port in {path} after {timeout} s")


def start_replica(build, uri, work, name, map_nice, log):
    port_file = os.path.join(work, f"port-{name}")
    process = subprocess.Popen(
        [os.path.join(build, "server", "locus-server"), "--listen", "127.0.0.1:0",
         "--store", "postgres:" + uri, "--port_file", port_file, "--map_nice", str(map_nice)],
        stdout=log, stderr=log)
    return process, f"127.0.0.1:{wait_for_port(port_file, process)}"


def run_load(build, servers, args, work, name, replicas):
    out = os.path.join(work, f"load-{name}.json")
    before = {n: cpu_seconds(p.pid) for n, p in replicas.items()}
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.time()
    run = subprocess.run(
        [os.path.join(build, "client", "load", "locus-load"), "--server", servers,
         "--concurrency", str(args.concurrency), "--duration_s", str(args.duration_s),
         "--warmup_s", "2", "--mix", args.mix, "--json", out],
        capture_output=True, text=True, timeout=args.duration_s + 120)
    wall = time.time() - started
    if run.returncode != 0:
        sys.exit(f"locus-load --server {servers} failed ({run.returncode}):\n{run.stderr}")
    cpu = {n: cpu_seconds(p.pid) - before[n] for n, p in replicas.items()}
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu["load"] = (after.ru_utime - children.ru_utime) + (after.ru_stime - children.ru_stime)
    with open(out) as f:
        report = json.load(f)
    return report, cpu, wall


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("build")
    parser.add_argument("--duration_s", type=int, default=20)
    parser.add_argument("--concurrency", type=int, default=4)
    parser.add_argument("--mix", default="foothold")
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--map_nice", type=int, default=0)
    args = parser.parse_args()
    build = os.path.abspath(args.build)

    work = tempfile.mkdtemp(prefix="locus-replicas-bench-")
    cluster = tempfile.mkdtemp(prefix="locus-pg-", dir="/tmp")  # short: the socket is there
    subprocess.run([CLUSTER_SCRIPT, "start", cluster], check=True, stdout=subprocess.DEVNULL)
    replicas = {}
    log = open(os.path.join(work, "programs.log"), "w")
    try:
        subprocess.run([os.path.join(PG_BIN, "psql"), "-X", "-q", "-h", cluster, "-U", "locus",
                        "-d", "postgres", "-c",
                        "CREATE DATABASE locus_bench TEMPLATE locus_template"], check=True)
        uri = f"postgresql://locus@/locus_bench?host={cluster}"
        replicas["A"], a = start_replica(build, uri, work, "A", args.map_nice, log)
        replicas["B"], b = start_replica(build, uri, work, "B", args.map_nice, log)
        subprocess.run([os.path.join(build, "sensor_bridge", "bridge", "locus-bridge"),
                        "--server", a, "--source", "sim", "--scenario", "obstacle-course",
                        "--steps", str(args.steps), "--noise-m", "0.02", "--seed", "5",
                        "--quiet"], check=True, stdout=log, stderr=log, timeout=600)
        time.sleep(2)  # B reads the frames A stored as it hears of them
        print(f"{args.steps} frames in the database; {os.cpu_count()} cores; locus-load "
              f"--concurrency {args.concurrency} --duration_s {args.duration_s} --mix {args.mix}; "
              f"replicas at --map_nice {args.map_nice}")
        # maps/s: answered OK (p50/p99 are over every answer, refusals
        # included); errors: the rest, by code at the line's end; CPU A/B: each
        # replica's CPU seconds over the run (warm-up included); ms/map: both
        # replicas' CPU per measured map; load: locus-load's own CPU.
        print(f"{'target':<18} {'maps/s':>7} {'p50 ms':>7} {'p99 ms':>7} {'errors':>6} "
              f"{'CPU A s':>7} {'CPU B s':>7} {'ms/map':>6} {'load s':>6}  load avg")
        figures = {}
        for name, servers in (("A alone", a), ("A,B round robin", f"{a},{b}")):
            report, cpu, wall = run_load(build, servers, args, work, name.split()[0], replicas)
            latency = report["latency_ms"]
            maps = max(report["count"], 1)
            ok = report["status"].get("OK", 0)
            figures[name] = report["qps"] * ok / maps  # maps answered OK a second
            refused = {code: n for code, n in report["status"].items() if code != "OK"}
            print(f"{name:<18} {figures[name]:>7.1f} {latency['p50']:>7.2f} "
                  f"{latency['p99']:>7.2f} {report['errors']:>6} {cpu['A']:>7.1f} "
                  f"{cpu['B']:>7.1f} {1000 * (cpu['A'] + cpu['B']) / maps:>6.2f} "
                  f"{cpu['load']:>6.1f}  {os.getloadavg()[0]:.1f} (wall {wall:.0f} s)"
                  f"{'; not OK: ' + str(refused) if refused else ''}")
        print(f"round robin / one replica: {figures['A,B round robin'] / max(figures['A alone'], 1e-9):.2f}x "
              f"(bounded by the {os.cpu_count()} cores the replicas, locus-load and "
              f"PostgreSQL share)")
    finally:
        for process in replicas.values():
            process.terminate()
            process.wait(timeout=30)
        subprocess.run([CLUSTER_SCRIPT, "stop", cluster], stdout=subprocess.DEVNULL)
        log.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
