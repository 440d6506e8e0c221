#!/usr/bin/env bash
# CPack makes the Debian packages from the build tree: `locus` (programs,
# systemd units; Depends from dpkg-shlibdeps) and `locus-dev` (libraries,
# headers, .proto files, CMake package); checked with dpkg-deb --info and
# --contents.
#   deb_package_test.sh BUILD_DIR
set -euo pipefail
BUILD_DIR=$(cd "$1" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/locus-deb-XXXXXX")
trap 'rm -rf "$WORK"' EXIT

(cd "$BUILD_DIR" && cpack -G DEB -B "$WORK" > "$WORK/cpack.log") ||
  { cat "$WORK/cpack.log"; exit 1; }
RUNTIME=$(ls "$WORK"/locus_*.deb)
DEV=$(ls "$WORK"/locus-dev_*.deb)

fail=0
check() {  # check WHAT FILE PATTERN: FILE must match the extended regex PATTERN
  if ! grep -Eq -- "$3" "$2"; then echo "FAIL: $1: no line matches '$3'"; fail=1; fi
}
dpkg-deb --info "$RUNTIME" > "$WORK/runtime.info"
dpkg-deb --contents "$RUNTIME" > "$WORK/runtime.contents"
dpkg-deb --info "$DEV" > "$WORK/dev.info"
dpkg-deb --contents "$DEV" > "$WORK/dev.contents"
cat "$WORK/runtime.info"

check "locus info" "$WORK/runtime.info" "^ Package: locus$"
check "locus info" "$WORK/runtime.info" "^ Version: [0-9]+\.[0-9]+\.[0-9]+"
check "locus info" "$WORK/runtime.info" "^ Architecture: $(dpkg --print-architecture)$"
# dpkg-shlibdeps found the shared libraries the programs link.
for dep in libgrpc\\+\\+ libprotobuf libabsl libopencv-core libssl libc6; do
  check "locus Depends" "$WORK/runtime.info" "^ Depends: .*${dep}"
done
for program in locus-server locus-bridge locus-console locus-load locus-planner locus-store; do
  check "locus contents" "$WORK/runtime.contents" "^-rwxr-xr-x .* \./usr/bin/${program}$"
done
for unit in locus-server.service locus-bridge.service; do
  check "locus contents" "$WORK/runtime.contents" " \./usr/lib/systemd/system/${unit}$"
done
if grep -Eq '\.(a|h|proto)$' "$WORK/runtime.contents"; then
  echo "FAIL: locus carries development files"; fail=1
fi

check "locus-dev info" "$WORK/dev.info" "^ Package: locus-dev$"
check "locus-dev info" "$WORK/dev.info" "^ Depends: .*libgrpc\+\+-dev"
for file in include/locus/client/terrain_map_client.h include/locus/locus/v1/frame.pb.h \
            share/locus/proto/locus/v1/terrain_map_service.proto lib/liblocus_core.a \
            lib/cmake/Locus/LocusConfig.cmake lib/cmake/Locus/LocusTargets.cmake; do
  check "locus-dev contents" "$WORK/dev.contents" " \./usr/${file}$"
done
if grep -q '/usr/bin/' "$WORK/dev.contents"; then
  echo "FAIL: locus-dev carries programs"; fail=1
fi
ls -l "$RUNTIME" "$DEV"
[ "$fail" -eq 0 ] && echo "PASS: $(basename "$RUNTIME") $(basename "$DEV")"
