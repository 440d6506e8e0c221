#!/usr/bin/env bash
# clang-tidy 14 (.clang-tidy: bugprone-*, performance-*, less the noisy
# ones) over the sources of core/, storage/, proto/, sensor_bridge/sim/ and
# program/ in a built tree (its compile_commands.json and generated headers),
# two files at a time; any finding fails. .ci/run runs it after the test
# suite. The gRPC layers (server/, client/, the bridge) are left to a run by
# hand (`deploy/clang_tidy.sh build server client`): their headers take
# about four times as long to analyse, past CI's time budget.
#   deploy/clang_tidy.sh [BUILD_DIR [FOLDER...]]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${1:-$ROOT/build}
shift || true
FOLDERS=("$@")
[ ${#FOLDERS[@]} -gt 0 ] || FOLDERS=(core storage proto sensor_bridge/sim program)
cd "$ROOT"
mapfile -t files < <(git ls-files "${FOLDERS[@]/%//*.cc}")
echo "deploy/clang_tidy.sh: ${#files[@]} files of ${FOLDERS[*]}"
printf '%s\n' "${files[@]}" |
  xargs -P "${LOCUS_TIDY_JOBS:-2}" -n 4 clang-tidy-14 -p "$BUILD_DIR" --quiet
echo "deploy/clang_tidy.sh: clean"
