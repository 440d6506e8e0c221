#!/usr/bin/env bash
# clang-tidy 14 (.clang-tidy: bugprone-*, performance-*, less the noisy
# ones) over the sources of every product folder (core/, storage/, proto/,
# program/, server/, client/, sensor_bridge/; not tests/) in a built tree
# (its compile_commands.json and generated headers), two jobs; any finding
# fails. .ci/run runs it after the test suite.
# clang-tidy loads deploy/clang_tidy_main_file.cc, a Clang plugin built
# here into BUILD_DIR (libclang-14-dev's headers): it walks only the main
# file's declarations, the only ones it reports on, not every header's
# (see the plugin's comment and deploy/README.md). Same findings; the
# gRPC folders' 105 files took 386 s of CPU with it, about 3.2 times as
# much without, which had kept server/, client/ and the bridge out of CI.
#   deploy/clang_tidy.sh [BUILD_DIR [FOLDER...]]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=$(cd "${1:-$ROOT/build}" && pwd)
shift || true
FOLDERS=("$@")
[ ${#FOLDERS[@]} -gt 0 ] || FOLDERS=(core storage proto program server client sensor_bridge)
cd "$ROOT"
PLUGIN=$BUILD_DIR/clang_tidy_main_file.so
if [ ! "$PLUGIN" -nt deploy/clang_tidy_main_file.cc ]; then
  # LLVM is built without RTTI: so is a plugin that derives from its classes.
  c++ -std=c++17 -shared -fPIC -fno-rtti -O1 -I"$(llvm-config-14 --includedir)" \
    deploy/clang_tidy_main_file.cc -o "$PLUGIN"
fi
mapfile -t files < <(git ls-files "${FOLDERS[@]/%//*.cc}")
echo "deploy/clang_tidy.sh: ${#files[@]} files of ${FOLDERS[*]}"
printf '%s\n' "${files[@]}" |
  xargs -P "${LOCUS_TIDY_JOBS:-2}" -n 2 clang-tidy-14 --load="$PLUGIN" -p "$BUILD_DIR" --quiet
echo "deploy/clang_tidy.sh: clean"
