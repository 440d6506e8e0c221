#!/bin/bash
# The soak's foothold maps against the store's depth over their ground, on a
# fresh server each time (so the server's uptime plays no part): N walks
# of the soak (tests/bench/soak.cc: obstacle course, 40 frames, 2 cm noise,
# seed 3), dated one after another 125 ms apart, then 400 foothold maps one
# at a time at fixed positions (a 0.25 m lattice over REGION). Prints the
# server's user CPU over the maps and locus-load's latency.
#
#   tests/bench/store_depth.sh N [REGION]    (BUILD=build by default)
set -euo pipefail
N=${1:?usage: store_depth.sh N [REGION]}
REGION=${2:-"2,-4;28,-4;28,4;2,4"}
B=${BUILD:-build}
D=$(mktemp -d /tmp/store-depth-XXXX)
trap 'kill $P 2>/dev/null || true; rm -rf "$D"' EXIT
PORT=$((30000 + RANDOM % 20000))
"$B/server/locus-server" --store "rocksdb:$D/store" --listen "127.0.0.1:$PORT" --cache_mb 256 \
  > "$D/server.log" 2>&1 &
P=$!
for _ in $(seq 50); do sleep 0.2; ss -ltn | grep -q ":$PORT " && break; done
NOW=$(date +%s%N)
for w in $(seq "$N"); do
  START=$((NOW - (N - w + 1) * 40 * 125000000))
  "$B/sensor_bridge/bridge/locus-bridge" --server "127.0.0.1:$PORT" --source sim \
    --scenario obstacle-course --steps 40 --noise-m 0.02 --seed 3 --source_id "soak-$w" \
    --start_time_ns "$START" --step_period_s 0.125 --quiet > "$D/bridge.log" 2>&1
done
TICKS=$(getconf CLK_TCK)
read -r U0 < <(awk '{print $14}' "/proc/$P/stat")
"$B/client/load/locus-load" --server "127.0.0.1:$PORT" --mix foothold --region "$REGION" \
  --requests 400 --concurrency 1 --seed 9 --json "$D/load.json" > "$D/load.log"
read -r U1 < <(awk '{print $14}' "/proc/$P/stat")
python3 - "$N" "$U0" "$U1" "$TICKS" "$D/load.json" <<'PY'
import json, sys
n, u0, u1, ticks, path = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
latency = json.load(open(path))["latency_ms"]
print(f"{n} walks: server user CPU {(u1 - u0) / ticks:.2f} s for 400 maps; "
      f"p50 {latency['p50']:.2f} ms, p99 {latency['p99']:.2f} ms")
PY
