#!/usr/bin/env bash
# deploy/sanitize.sh address|thread: builds a sanitizer tree with clang and
# runs its tests (tests/README.md, "Sanitizers and fuzzing").
#
#   address  build-asan/: every target, AddressSanitizer + LeakSanitizer +
#            UndefinedBehaviorSanitizer (float-cast-overflow too), and the
#            fuzz targets (LOCUS_FUZZ, run by deploy/fuzz.sh); the WHOLE suite.
#   thread   build-tsan/: ThreadSanitizer, only the concurrency tests
#            (LOCUS_TSAN_TARGETS below) and the TSan self-test (tests/tsan).
#
# LOCUS_SANITIZE_TARGETS="t1 t2 ..." builds and runs only those targets
# instead (deploy/ci_sanitizers.sh: the subset CI can afford).
#
# A sanitizer report anywhere fails the step: in a test, and in a program a
# test starts (locus-server, locus-bridge, ...), whose output the test may
# not read: ASan/UBSan reports go to files in $BUILD/sanitizer-reports,
# printed and counted after the run. Build dirs: $LOCUS_ASAN_BUILD_DIR,
# $LOCUS_TSAN_BUILD_DIR. Assumes the dependencies are installed
# (deploy/install_deps.sh; deploy/test.sh runs it).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
KIND=${1:?usage: deploy/sanitize.sh address|thread}
JOBS=${LOCUS_BUILD_JOBS:-$(nproc)}
CXX=${LOCUS_SANITIZE_CXX:-clang++-14}

# The concurrency tests: everything with threads of its own, a WorkerPool,
# an in-process or child locus-server, or a client's background threads.
LOCUS_TSAN_TARGETS=(
  locus_tsan_frame_tally locus_tsan_absl_sync
  core_locus_solver_threads_test core_locus_solver_cancellation_test
  storage_frame_store_test
  server_worker_pool_test server_work_tracker_test server_task_timer_test
  server_image_queue_test server_image_queue_subimage_test server_frame_listeners_test
  server_frame_cache_test server_map_watch_test server_terrain_map_service_test
  server_map_request_limits_test server_map_budget_test server_subimage_service_test
  server_store_health_test server_locus_server_storage_test server_undecodable_messages_test
  server_field_violation_details_test server_simulated_walk_test server_main_test
  client_elevation_map_watch_test client_terrain_map_client_test client_bridge_delivery_test
)

case "$KIND" in
  address)
    BUILD_DIR=${LOCUS_ASAN_BUILD_DIR:-$ROOT/build-asan}
    CONFIG=(-DLOCUS_SANITIZE=address,undefined -DLOCUS_FUZZ=ON)
    TARGETS=(all)
    ;;
  thread)
    BUILD_DIR=${LOCUS_TSAN_BUILD_DIR:-$ROOT/build-tsan}
    CONFIG=(-DLOCUS_SANITIZE=thread -DLOCUS_FUZZ=OFF)
    TARGETS=("${LOCUS_TSAN_TARGETS[@]}")
    ;;
  *)
    echo "usage: deploy/sanitize.sh address|thread" >&2
    exit 2
    ;;
esac
if [ -n "${LOCUS_SANITIZE_TARGETS:-}" ]; then
  read -r -a TARGETS <<< "$LOCUS_SANITIZE_TARGETS"
fi

cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="$CXX" "${CONFIG[@]}" > "$BUILD_DIR.configure.log" 2>&1 ||
  { cat "$BUILD_DIR.configure.log"; exit 1; }

REPORTS="$BUILD_DIR/sanitizer-reports"
rm -rf "$REPORTS"
mkdir -p "$REPORTS"
# shellcheck source=deploy/sanitizer_env.sh
. "$ROOT/deploy/sanitizer_env.sh" "$KIND" "$REPORTS"

# gtest_discover_tests runs each test binary at build time: the options
# above apply to that too.
cmake --build "$BUILD_DIR" -j "$JOBS" --target "${TARGETS[@]}"

cd "$BUILD_DIR"
TEST_SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/locus-$KIND-tests-XXXXXX")
trap 'rm -rf "$TEST_SCRATCH"' EXIT
status=0
# Tests of targets this tree does not build are listed as *_NOT_BUILT.
TMPDIR="$TEST_SCRATCH" ctest --output-on-failure -j "$JOBS" --timeout 900 -E '_NOT_BUILT$' ||
  status=$?

reports=$(find "$REPORTS" -type f | sort)
if [ -n "$reports" ]; then
  echo "deploy/sanitize.sh $KIND: $(echo "$reports" | wc -l) sanitizer report(s):"
  for report in $reports; do
    echo "=== $report"
    cat "$report"
  done
  status=1
fi
exit $status
