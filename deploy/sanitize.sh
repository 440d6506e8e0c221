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
# The tests to run: every test the tree has, or (a target list) only those
# labelled with a listed target (tests/CMakeLists.txt labels each test with
# its target), so tests of programs this tree does not build are not run.
EXCLUDE='_NOT_BUILT$'
SELECT=()
if [ -n "${LOCUS_SANITIZE_TARGETS:-}" ]; then
  read -r -a TARGETS <<< "$LOCUS_SANITIZE_TARGETS"
  labels=$(IFS='|'; echo "${TARGETS[*]}")
  SELECT=(-L "^($labels)\$")
fi
# The TSan job means something only with its self-test (tests/tsan): built
# and run in every thread tree, first, and required to be there.
TSAN_SELF_TEST=(locus_tsan_absl_sync locus_tsan_frame_tally locus_tsan_reactor)
if [ "$KIND" = thread ]; then
  for target in "${TSAN_SELF_TEST[@]}"; do
    [[ " ${TARGETS[*]} " == *" $target "* ]] || TARGETS+=("$target")
  done
fi

# ccache when present (a developer's machine); a clean CI machine compiles
# everything (deploy/README.md has both times).
LAUNCHER=()
if command -v ccache > /dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# A target list is built as one target, locus_build_set (cmake/
# LocusSanitizers.cmake), so its targets build side by side on every core.
BUILD_TARGET=all
BUILD_SET=
if [ "${TARGETS[*]}" != all ]; then
  BUILD_TARGET=locus_build_set
  BUILD_SET=$(IFS=';'; echo "${TARGETS[*]}")
fi
mkdir -p "$BUILD_DIR"
cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="$CXX" "${LAUNCHER[@]}" "${CONFIG[@]}" -DLOCUS_BUILD_SET="$BUILD_SET" \
  > "$BUILD_DIR.configure.log" 2>&1 || { cat "$BUILD_DIR.configure.log"; exit 1; }

REPORTS="$BUILD_DIR/sanitizer-reports"
rm -rf "$REPORTS"
mkdir -p "$REPORTS"
# shellcheck source=deploy/sanitizer_env.sh
. "$ROOT/deploy/sanitizer_env.sh" "$KIND" "$REPORTS"

# gtest_discover_tests runs each test binary at build time: the options
# above apply to that too.
cmake --build "$BUILD_DIR" -j "$JOBS" --target "$BUILD_TARGET"

cd "$BUILD_DIR"
TEST_SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/locus-$KIND-tests-XXXXXX")
trap 'rm -rf "$TEST_SCRATCH"' EXIT
status=0
if [ "$KIND" = thread ]; then
  # The deliberate races (a plain one, and one in a gRPC reactor) must be
  # reported and the race-free twin be silent (tests/tsan/README.md);
  # without all three tests this step fails.
  self_tests='^locus_tsan_(reports_deliberate_race|silent_on_race_free_twin|reports_reactor_race)$'
  ran=$(ctest -N -R "$self_tests" | grep -c 'Test *#' || true)
  if [ "$ran" -ne 3 ]; then
    echo "deploy/sanitize.sh thread: the TSan self-test is missing ($ran of 3 tests)" >&2
    exit 1
  fi
  TMPDIR="$TEST_SCRATCH" ctest --output-on-failure -R "$self_tests" || exit 1
  EXCLUDE="$EXCLUDE|$self_tests"
fi
# Tests of targets this tree does not build are listed as *_NOT_BUILT.
TMPDIR="$TEST_SCRATCH" ctest --output-on-failure -j "$JOBS" --timeout 900 "${SELECT[@]}" -E "$EXCLUDE" ||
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
