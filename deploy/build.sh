#!/usr/bin/env bash
# Installs dependencies, configures and builds Locus (Release) into $LOCUS_BUILD_DIR
# (default: build/ at the repository root).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${LOCUS_BUILD_DIR:-$ROOT/build}
"$ROOT/deploy/install_deps.sh"
cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$(nproc)" "$@"
