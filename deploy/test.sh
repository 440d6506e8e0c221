#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (CTest), in parallel.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${LOCUS_BUILD_DIR:-$ROOT/build}
"$ROOT/deploy/install_buf.sh"  # buf, found by the configure step (CTest deploy_buf_lint)
"$ROOT/deploy/build.sh"
cd "$BUILD_DIR"
# Every test's scratch files go to one directory removed afterwards
# (gtest's TempDir() and mkdtemp honour TMPDIR), so runs leave nothing in /tmp.
TEST_SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/locus-tests-XXXXXX")
trap 'rm -rf "$TEST_SCRATCH"' EXIT
export TMPDIR="$TEST_SCRATCH"
ctest --output-on-failure -j "$(nproc)" --timeout 900
