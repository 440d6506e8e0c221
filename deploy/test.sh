#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (CTest), in parallel.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${LOCUS_BUILD_DIR:-$ROOT/build}
"$ROOT/deploy/build.sh"
cd "$BUILD_DIR"
ctest --output-on-failure -j "$(nproc)" --timeout 900
