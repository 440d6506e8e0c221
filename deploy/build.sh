#!/usr/bin/env bash
# Installs dependencies, configures and builds Locus (Release) into $LOCUS_BUILD_DIR
# (default: build/ at the repository root).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${LOCUS_BUILD_DIR:-$ROOT/build}
"$ROOT/deploy/install_deps.sh"
# ccache when installed: .ci/run's core-only build and this one then compile
# the core once.
LAUNCHER=()
if command -v ccache > /dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}"
cmake --build "$BUILD_DIR" -j "$(nproc)" "$@"
