#!/usr/bin/env bash
# deploy/ci_sanitizers.sh [asan|fuzz|tsan]: the sanitizer and fuzzing steps
# of CI, sized for a 2-core machine (tests/README.md, "Sanitizers and
# fuzzing"; deploy/README.md has their measured times). .ci/run runs all
# three, after the test suite and clang-tidy.
# No argument: all three, in this order. Each step is bounded in time: past its limit
# (LOCUS_CI_ASAN_LIMIT, LOCUS_CI_FUZZ_LIMIT, LOCUS_CI_TSAN_LIMIT, seconds)
# it is killed, build and tests with it, and fails.
#
#   asan  build-asan/, only the targets below: the in-process tests of core,
#         proto, storage, server and the scanner driver (every one that
#         decodes input from outside: frames, map and subimage requests,
#         field limits, store records, raw scans, tokens) under ASan + LSan +
#         UBSan (float-cast-overflow too), and the fuzz targets, whose seeds
#         run once as ctests.
#   fuzz  each libFuzzer target of build-asan/ for $LOCUS_FUZZ_SECONDS (30)
#         from its seeds (deploy/fuzz.sh); prints each one's executions.
#   tsan  build-tsan/: the concurrency tests under ThreadSanitizer, after its
#         self-test (a deliberate race that must be reported, and its
#         race-free twin that must stay silent; deploy/sanitize.sh).
#
# Not here, for time: the client programs and the integration tests, whose
# child processes `deploy/sanitize.sh address` (the whole suite) covers by
# hand. Any report, crash, leak or failing test fails the step.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)

# Integration tests start programs this subset does not build; the client
# library's tests are left to the full run for the same time reason.
# Left out for time too (cold on this machine, CPU of build + tests under
# ASan, deploy/README.md): four tests of geometry and budgets on simulated
# scenes, which decode no input from outside and cost the most for what
# ASan adds there: core_subimage_rect_test (118 s: exhaustive pixel sweeps;
# core_subimage_rect_overflow_test, the UBSan finding on a hostile field of
# view, stays), core_locus_solver_occlusion_test (107 s: four noise levels
# of one trench), server_map_budget_test (100 s: 2,000-frame stores)
# and core_locus_map_accumulator_test (36 s). With them the step took
# about 12.4 min of CI's two cores, without them about 9.4 min.
# `deploy/sanitize.sh address` runs them, and the whole suite, by hand.
ASAN_TARGETS=(
  locus_fuzz_seeds locus_frame_fuzzer locus_map_fuzzer locus_record_fuzzer locus_raw_scan_fuzzer
  core_scanner_model_test core_polygon_test core_locus_solver_plane_test
  core_locus_solver_fusion_test core_locus_solver_image_border_test
  core_locus_solver_cancellation_test core_range_pyramid_test core_ground_footprint_test
  core_subimage_rect_overflow_test core_locus_solver_finite_cells_test
  proto_frame_conversion_test proto_map_request_conversion_test
  proto_elevation_map_conversion_test proto_subimage_conversion_test proto_field_limits_test
  storage_frame_store_test storage_rocksdb_frame_store_test storage_record_format_test
  storage_store_salvage_test
  server_image_queue_test server_image_queue_subimage_test server_map_request_limits_test
  server_terrain_map_service_test server_undecodable_messages_test
  server_field_violation_details_test server_auth_roles_test
  server_auth_ingest_sources_test server_auth_token_file_test
  device_scanner_driver_test
)
TSAN_TARGETS=(
  locus_tsan_frame_tally locus_tsan_reactor locus_tsan_absl_sync
  core_locus_solver_threads_test
  server_worker_pool_test server_work_tracker_test server_task_timer_test
  server_frame_listeners_test server_frame_cache_test
)
# Not in the TSan set: server_map_watch_test. Under suppressions.txt its
# only reports are gRPC's hand-off of a call between its threads: the
# reactor's Finish/StartWrite on a map worker or the timer thread, then
# OnDone's `delete this` and the ServerContext's interceptors torn down on a
# gRPC thread, ordered by atomics inside libgrpc that TSan cannot see
# (tests/tsan/README.md, "What TSan cannot see"; locus_tsan_reactor gets the
# same report on a race-free reactor). A suppression of those frames would
# hide a reactor's real races, so the test is left out rather than muted.

# step NAME LIMIT COMMAND...: runs COMMAND, killed with everything it
# started (timeout signals its whole process group) after LIMIT seconds.
step() {
  local name=$1 limit=$2
  shift 2
  local start status=0
  start=$(date +%s)
  echo "=== ci_sanitizers: $name (limit $limit s)"
  timeout --kill-after=30 "$limit" "$@" || status=$?
  if [ "$status" -eq 124 ] || [ "$status" -eq 137 ]; then
    echo "=== ci_sanitizers: $name FAILED: over its limit of $limit s" >&2
  elif [ "$status" -ne 0 ]; then
    echo "=== ci_sanitizers: $name FAILED (exit $status) in $(($(date +%s) - start)) s" >&2
  fi
  [ "$status" -eq 0 ] || return 1
  echo "=== ci_sanitizers: $name passed in $(($(date +%s) - start)) s"
}

asan() {
  step "ASan+UBSan tests" "${LOCUS_CI_ASAN_LIMIT:-2100}" env LOCUS_SANITIZE_TARGETS="${ASAN_TARGETS[*]}" \
    "$ROOT/deploy/sanitize.sh" address
}
fuzz() {
  step "fuzzing" "${LOCUS_CI_FUZZ_LIMIT:-400}" "$ROOT/deploy/fuzz.sh" "${LOCUS_FUZZ_SECONDS:-30}"
}
tsan() {
  step "TSan tests" "${LOCUS_CI_TSAN_LIMIT:-1200}" env LOCUS_SANITIZE_TARGETS="${TSAN_TARGETS[*]}" \
    "$ROOT/deploy/sanitize.sh" thread
}

case "${1:-all}" in
  asan) asan ;;
  fuzz) fuzz ;;
  tsan) tsan ;;
  all) asan && fuzz && tsan ;;
  *)
    echo "usage: deploy/ci_sanitizers.sh [asan|fuzz|tsan]" >&2
    exit 2
    ;;
esac
