#!/usr/bin/env python3
"""The deploy/ files this machine cannot run, checked as far as it can:

* the systemd units: `systemd-analyze verify` (ExecStart pointed at the
  built program) and `systemd-analyze security --offline` below an exposure
  of 3.0, where systemd-analyze is installed; the settings the hardening
  promises (Restart=on-failure, StateDirectory, DynamicUser, ...) either way;
* compose.yaml and kubernetes/*.yaml parse as YAML and hold what the README
  says (server + bridge on the simulator + console; a StatefulSet with its
  store on a volume claim and gRPC health probes on the gRPC port; the
  cluster mode's Deployment of two or more replicas with those probes, its
  --store=postgres:$(VAR) URI from a Secret, a headless Service and a
  PodDisruptionBudget selecting its pods);
* the container file: two stages on Debian 12;
* every program they start exists and every flag they give it is in that
  program's --help.

  deploy_files_test.py DEPLOY_DIR NAME=PROGRAM_PATH...
"""

import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

import yaml

FAILURES = []


def fail(message):
    FAILURES.append(message)
    print("FAIL:", message)


def unit_settings(path):
    """[(key, value)] of a unit file, in order (comments and sections dropped)."""
    settings = []
    with open(path) as unit:
        for line in unit:
            line = line.strip()
            if not line or line.startswith(("#", ";", "[")):
                continue
            key, _, value = line.partition("=")
            settings.append((key.strip(), value.strip()))
    return settings


def check_unit(path, programs, commands):
    name = os.path.basename(path)
    settings = dict(unit_settings(path))
    wanted = {
        "Restart": "on-failure",
        "DynamicUser": "yes",
        "NoNewPrivileges": "yes",
        "ProtectSystem": "strict",
    }
    if name == "locus-server.service":
        wanted["StateDirectory"] = "locus"
    for key, value in wanted.items():
        if settings.get(key) != value:
            fail(f"{name}: {key}={settings.get(key)}, want {value}")
    exec_start = shlex.split(settings["ExecStart"])
    commands.append((name, [a for a in exec_start if not a.startswith("$")]))
    if name == "locus-server.service":
        store = next(a for a in exec_start if a.startswith("rocksdb:"))
        if not store.startswith("rocksdb:/var/lib/" + settings["StateDirectory"] + "/"):
            fail(f"{name}: the store {store} is not in the state directory")

    if shutil.which("systemd-analyze") is None:
        print(f"{name}: systemd-analyze not installed; settings checked only")
        return
    program = os.path.basename(exec_start[0])
    with tempfile.TemporaryDirectory() as scratch:
        copy = os.path.join(scratch, name)
        with open(path) as unit, open(copy, "w") as out:
            out.write(unit.read().replace(exec_start[0], programs[program]))
        verify = subprocess.run(["systemd-analyze", "verify", copy], capture_output=True,
                                text=True, timeout=60)
        if verify.returncode != 0 or verify.stderr.strip():
            fail(f"{name}: systemd-analyze verify: {verify.stderr.strip()}")
        security = subprocess.run(["systemd-analyze", "security", "--offline=yes",
                                   "--threshold=30", "--no-pager", copy],
                                  capture_output=True, text=True, timeout=60)
        overall = [l for l in security.stdout.splitlines() if "Overall exposure" in l]
        print(f"{name}: verify {'failed' if verify.returncode else 'OK'}; "
              f"{overall[-1].strip() if overall else security.stdout[-200:]}")
        if security.returncode != 0:
            fail(f"{name}: systemd-analyze security: exposure above 3.0")


def check_compose(path, commands):
    with open(path) as f:
        compose = yaml.safe_load(f)
    services = compose.get("services", {})
    for want in ("server", "bridge", "console"):
        if want not in services:
            fail(f"compose.yaml: no service {want}")
    for name, service in services.items():
        command = service.get("command")
        if not isinstance(command, list):
            fail(f"compose.yaml: {name}: command must be a list")
            continue
        commands.append((f"compose.yaml {name}", [str(a) for a in command]))
        test = service.get("healthcheck", {}).get("test")
        if test:
            commands.append((f"compose.yaml {name} healthcheck", [str(a) for a in test[1:]]))
    bridge = services.get("bridge", {}).get("command", [])
    if "sim" not in bridge:
        fail("compose.yaml: the bridge does not run the simulator")
    if services.get("bridge", {}).get("depends_on", {}).get("server", {}).get(
            "condition") != "service_healthy":
        fail("compose.yaml: the bridge does not wait for a healthy server")


def check_probes(where, container):
    ports = {p["containerPort"] for p in container.get("ports", [])}
    for probe in ("livenessProbe", "readinessProbe"):
        grpc = container.get(probe, {}).get("grpc")
        if grpc is None or grpc.get("port") not in ports:
            fail(f"{where} {container['name']}: {probe} is not a gRPC health probe on a "
                 f"container port")


def check_statefulset(document, file_name, commands):
    """One server per rover: its RocksDB store on a claimed volume."""
    spec = document["spec"]
    claims = {c["metadata"]["name"] for c in spec.get("volumeClaimTemplates", [])}
    if not claims:
        fail("StatefulSet: no volumeClaimTemplates (the store's persistent volume)")
    for container in spec["template"]["spec"]["containers"]:
        commands.append((f"{file_name} {container['name']}",
                         container["command"] + container.get("args", [])))
        check_probes("StatefulSet", container)
        store = next((a for a in container["command"] if a.startswith("--store=")), "")
        store_dir = store.removeprefix("--store=rocksdb:")
        mounted = [m for m in container.get("volumeMounts", [])
                   if m["name"] in claims and store_dir.startswith(m["mountPath"] + "/")]
        if not mounted:
            fail(f"StatefulSet {container['name']}: {store} is not on a claimed volume")


def check_deployment(document, file_name, commands):
    """Stateless replicas over PostgreSQL: the URI from a Secret, no volume
    for a store, two or more replicas."""
    spec = document["spec"]
    name = document["metadata"]["name"]
    if spec.get("replicas", 1) < 2:
        fail(f"Deployment {name}: {spec.get('replicas', 1)} replicas, want 2 or more")
    for container in spec["template"]["spec"]["containers"]:
        commands.append((f"{file_name} {container['name']}",
                         container["command"] + container.get("args", [])))
        check_probes(f"Deployment {name}", container)
        store = next((a for a in container["command"] if a.startswith("--store=")), "")
        variable = re.fullmatch(r"--store=postgres:\$\(([A-Z_]+)\)", store)
        if variable is None:
            fail(f"Deployment {name}: {store or 'no --store'}: want --store=postgres:$(VAR), "
                 f"the URI from a Secret")
            continue
        env = {e["name"]: e for e in container.get("env", [])}
        secret = env.get(variable.group(1), {}).get("valueFrom", {}).get("secretKeyRef")
        if secret is None:
            fail(f"Deployment {name}: ${variable.group(1)} is not from a Secret")


def selects(selector, labels):
    return bool(selector) and all(labels.get(k) == v for k, v in selector.items())


def check_replica_set_around(documents, file_name):
    """A Deployment's pods have a headless Service (dns:/// round robin
    finds every replica) and a PodDisruptionBudget."""
    for deployment in (d for d in documents if d["kind"] == "Deployment"):
        labels = deployment["spec"]["template"]["metadata"]["labels"]
        name = deployment["metadata"]["name"]
        ports = {p["name"] for c in deployment["spec"]["template"]["spec"]["containers"]
                 for p in c.get("ports", []) if "name" in p}
        services = [s for s in documents if s["kind"] == "Service"
                    and selects(s["spec"].get("selector"), labels)]
        if not any(s["spec"].get("clusterIP") == "None"
                   and any(p.get("targetPort") in ports for p in s["spec"].get("ports", []))
                   for s in services):
            fail(f"{file_name}: no headless Service selects Deployment {name}'s pods on "
                 f"a container port")
        budgets = [b for b in documents if b["kind"] == "PodDisruptionBudget"
                   and selects(b["spec"].get("selector", {}).get("matchLabels"), labels)]
        if not budgets:
            fail(f"{file_name}: no PodDisruptionBudget selects Deployment {name}'s pods")
        for budget in budgets:
            spec = budget["spec"]
            if "maxUnavailable" not in spec and "minAvailable" not in spec:
                fail(f"{file_name}: PodDisruptionBudget {budget['metadata']['name']}: "
                     f"neither maxUnavailable nor minAvailable")


def check_kubernetes(path, commands):
    with open(path) as f:
        documents = [d for d in yaml.safe_load_all(f) if d]
    file_name = os.path.basename(path)
    kinds = [d["kind"] for d in documents]
    print(f"{file_name}: {', '.join(kinds)}")
    for document in documents:
        if document["kind"] == "StatefulSet":
            check_statefulset(document, file_name, commands)
        elif document["kind"] == "Deployment":
            check_deployment(document, file_name, commands)
    check_replica_set_around(documents, file_name)


def check_dockerfile(path, commands):
    with open(path) as f:
        lines = [l.strip() for l in f if l.strip() and not l.startswith("#")]
    stages = [l.split()[1] for l in lines if l.upper().startswith("FROM ")]
    if len(stages) < 2 or not all(re.fullmatch(r"debian:12(-slim)?", s) for s in stages):
        fail(f"Dockerfile: stages {stages}, want two or more on debian:12")
    cmd = [l for l in lines if l.startswith("CMD ")]
    if cmd:
        commands.append(("Dockerfile CMD", yaml.safe_load(cmd[-1][4:])))


def help_text(program_path):
    run = subprocess.run([program_path, "--help"], capture_output=True, text=True, timeout=30)
    return run.stdout + run.stderr


def check_flags(commands, programs):
    helps = {}
    for where, command in commands:
        program = os.path.basename(command[0])
        if program not in programs:
            fail(f"{where}: {program} is not a Locus program")
            continue
        if program not in helps:
            helps[program] = help_text(programs[program])
        listed = set(re.findall(r"--([A-Za-z0-9_]+)", helps[program]))
        flags = [a[2:].split("=", 1)[0] for a in command[1:] if a.startswith("--")]
        missing = [f for f in flags if f not in listed]
        if missing:
            fail(f"{where}: {program} --help does not list --{', --'.join(missing)}")
        subcommand = command[1] if len(command) > 1 and not command[1].startswith("-") else None
        if subcommand and not re.search(rf"\b{subcommand}\b", helps[program]):
            fail(f"{where}: {program} --help does not name the command {subcommand}")
        if not missing:
            print(f"{where}: {program}, {len(flags)} flags, all in its --help")


def main():
    deploy_dir = sys.argv[1]
    programs = {name: os.path.abspath(path)
                for name, path in (arg.split("=", 1) for arg in sys.argv[2:])}
    commands = []
    for unit in ("locus-server.service", "locus-bridge.service"):
        check_unit(os.path.join(deploy_dir, "systemd", unit), programs, commands)
    check_compose(os.path.join(deploy_dir, "compose.yaml"), commands)
    kube_dir = os.path.join(deploy_dir, "kubernetes")
    for name in sorted(os.listdir(kube_dir)):
        if name.endswith(".yaml"):
            check_kubernetes(os.path.join(kube_dir, name), commands)
    check_dockerfile(os.path.join(deploy_dir, "container", "Dockerfile"), commands)
    check_flags(commands, programs)
    if FAILURES:
        print(f"{len(FAILURES)} failures")
        return 1
    print(f"PASS: {len(commands)} commands in deploy/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
