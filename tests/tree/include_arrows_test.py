#!/usr/bin/env python3
"""No file includes against the arrows of DESIGN.md ("Libraries and the
direction of dependencies"), read from the #include lines of the product
folders:

    core           -> (nothing of Locus; Eigen, OpenCV, Abseil)
    sensor_bridge/sim -> core                (the simulator: core only)
    sensor_bridge/device -> core, sim        (scanner drivers, the emulator: no gRPC)
    proto          -> core, the generated messages, protobuf   (no gRPC)
    storage        -> core, RocksDB          (no proto, no gRPC)
    server         -> core, proto (messages and stubs), storage, gRPC
    client         -> core, proto (messages and stubs), gRPC
    sensor_bridge/bridge -> core, sim, device, client, proto, gRPC

  include_arrows_test.py SOURCE_DIR
"""

import os
import re
import sys

# What an include line names, by its path's start.
KINDS = [
    ("locus/v1/", "proto_gen"),  # generated messages and stubs
    ("google/rpc/", "proto_gen"),
    ("google/protobuf/", "protobuf"),
    ("grpcpp/", "grpc"),
    ("grpc/", "grpc"),
    ("rocksdb/", "rocksdb"),
    ("core/", "core"),
    ("proto/", "proto"),
    ("storage/", "storage"),
    ("server/", "server"),
    ("client/", "client"),
    ("sensor_bridge/sim/", "sim"),
    ("sensor_bridge/bridge/", "bridge"),
    ("sensor_bridge/device/", "device"),
    ("tests/", "tests"),
]
KIND_NAMES = {kind for _, kind in KINDS}

# Folder -> what its files may include (anything not a KIND is external
# and allowed: the standard library, Abseil, Eigen, OpenCV, GDAL, ...).
ALLOWED = {
    "core": {"core"},
    "sensor_bridge/sim": {"core", "sim"},
    "sensor_bridge/device": {"core", "sim", "device"},
    "proto": {"core", "proto", "proto_gen", "protobuf"},
    "storage": {"core", "storage", "rocksdb"},
    "server": {"core", "proto", "proto_gen", "protobuf", "storage", "server", "grpc"},
    "client": {"core", "proto", "proto_gen", "protobuf", "client", "grpc"},
    "sensor_bridge/bridge": {"core", "sim", "device", "client", "proto", "proto_gen", "protobuf",
                             "bridge", "grpc"},
}
# proto/ converts messages; only client and server see the gRPC stubs.
STUBS = re.compile(r"\.grpc\.pb\.h$")
STUB_USERS = {"server", "client", "sensor_bridge/bridge"}

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')


def kind_of(path):
    for prefix, kind in KINDS:
        if path.startswith(prefix):
            return kind
    return None


def main():
    root = sys.argv[1]
    violations = []
    files = 0
    for folder, allowed in ALLOWED.items():
        for directory, _, names in os.walk(os.path.join(root, folder)):
            for name in names:
                if not name.endswith((".h", ".cc")):
                    continue
                path = os.path.join(directory, name)
                relative = os.path.relpath(path, root)
                files += 1
                with open(path, encoding="utf-8") as source:
                    for number, line in enumerate(source, 1):
                        match = INCLUDE.match(line)
                        if not match:
                            continue
                        included = match.group(1)
                        kind = kind_of(included)
                        if kind is not None and kind not in allowed:
                            violations.append(f"{relative}:{number}: {folder} includes "
                                              f"{included} ({kind})")
                        if STUBS.search(included) and folder not in STUB_USERS:
                            violations.append(f"{relative}:{number}: {folder} includes the "
                                              f"gRPC stubs {included}")
    for violation in violations:
        print("FAIL:", violation)
    if files < 100:
        print(f"FAIL: only {files} files found under {root}: wrong SOURCE_DIR?")
        return 1
    print(f"{files} files, {len(violations)} includes against the arrows")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
