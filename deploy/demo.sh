#!/usr/bin/env bash
# Sets up, builds and runs the main job: locus-server on the embedded RocksDB
# store, locus-bridge streaming a simulated walk over the obstacle course,
# and locus-console requesting a map, written to out/map.png (+ out/map.json).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${LOCUS_BUILD_DIR:-$ROOT/build}
OUT=${LOCUS_DEMO_OUT:-$ROOT/out}
STEPS=${LOCUS_DEMO_STEPS:-12}
"$ROOT/deploy/build.sh" --target locus-server locus-bridge locus-console

mkdir -p "$OUT"
STORE="$OUT/store"
rm -rf "$STORE" "$OUT/port"
"$BUILD_DIR/server/locus-server" --listen 127.0.0.1:0 --store "rocksdb:$STORE" \
  --port_file "$OUT/port" > "$OUT/server.log" 2>&1 &
SERVER_PID=$!
trap 'kill $SERVER_PID 2>/dev/null || true; wait $SERVER_PID 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do [ -s "$OUT/port" ] && break; sleep 0.1; done
[ -s "$OUT/port" ] || { echo "locus-server did not start:"; cat "$OUT/server.log"; exit 1; }
ADDR="127.0.0.1:$(cat "$OUT/port")"
echo "locus-server on $ADDR (store $STORE)"

"$BUILD_DIR/sensor_bridge/bridge/locus-bridge" --server "$ADDR" --source sim \
  --scenario obstacle-course --steps "$STEPS" --noise-m 0.02 --seed 1

# The walk heads +x from the origin, 0.5 m a step: map the ground it saw.
"$BUILD_DIR/client/locus-console" map --server "$ADDR" --frame world \
  --polygon "0,-4;12,-4;12,4;0,4" --resolution 0.05 \
  --png "$OUT/map.png" --json "$OUT/map.json"
echo "Map written to $OUT/map.png (metadata in $OUT/map.json)"
