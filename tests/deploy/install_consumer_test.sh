#!/usr/bin/env bash
# `cmake --install` of the build tree into a fresh prefix puts every program,
# library, public header, .proto file and the CMake package there, and an
# outside project (tests/deploy/consumer) configures with find_package(Locus),
# builds and runs against that prefix alone.
#   install_consumer_test.sh BUILD_DIR CONSUMER_SOURCE_DIR
set -euo pipefail
BUILD_DIR=$(cd "$1" && pwd)
CONSUMER_DIR=$(cd "$2" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/locus-install-XXXXXX")
trap 'rm -rf "$WORK"' EXIT
PREFIX=$WORK/prefix

cmake --install "$BUILD_DIR" --prefix "$PREFIX" > "$WORK/install.log"
echo "installed $(wc -l < "$WORK/install.log") files into $PREFIX"

fail=0
expect() {
  if [ ! -e "$PREFIX/$1" ]; then echo "FAIL: $1 not installed"; fail=1; fi
}
for program in locus-server locus-bridge locus-console locus-load locus-planner locus-store; do
  expect "bin/$program"
done
for header in core/pose.h core/locus_solver.h proto/conversions.h storage/frame_store.h \
              client/terrain_map_client.h server/locus_server.h sensor_bridge/sim/walk.h \
              locus/v1/frame.pb.h locus/v1/terrain_map_service.grpc.pb.h google/rpc/status.pb.h; do
  expect "include/locus/$header"
done
for proto in locus/v1/geometry.proto locus/v1/frame.proto locus/v1/elevation_map.proto \
             locus/v1/terrain_map_service.proto google/rpc/status.proto buf.yaml; do
  expect "share/locus/proto/$proto"
done
for library in core proto proto_messages proto_grpc storage client console sim; do
  expect "lib/liblocus_${library}.a"
done
expect lib/liblocus_server_lib.a
expect lib/cmake/Locus/LocusConfig.cmake
expect lib/cmake/Locus/LocusConfigVersion.cmake
expect lib/systemd/system/locus-server.service
expect lib/systemd/system/locus-bridge.service
# Nothing of the build or source tree leaks into the installed package.
if grep -rl -e "$BUILD_DIR" -e "$(cd "$CONSUMER_DIR/../../.." && pwd)/" "$PREFIX/lib/cmake"; then
  echo "FAIL: the CMake package names the build or source tree"; fail=1
fi
[ "$fail" -eq 0 ] || exit 1

# The consumer sees only the installed prefix (and the system's packages).
cmake -S "$CONSUMER_DIR" -B "$WORK/consumer" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$PREFIX" ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER} \
      > "$WORK/configure.log" || { cat "$WORK/configure.log"; exit 1; }
grep "Locus_DIR" "$WORK/consumer/CMakeCache.txt"
cmake --build "$WORK/consumer" > "$WORK/build.log" 2>&1 || { cat "$WORK/build.log"; exit 1; }
"$WORK/consumer/locus_consumer" "unix:$WORK/nothing-listens-here.sock"
echo "PASS: find_package(Locus) from $PREFIX"
