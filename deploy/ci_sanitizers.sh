#!/usr/bin/env bash
# deploy/ci_sanitizers.sh: the sanitizer and fuzzing steps meant for CI,
# sized for a 2-core machine (tests/README.md, "Sanitizers and fuzzing").
# Not called by .ci/run yet: its time on a quiet 2-core machine is not
# measured (a run on a machine at load 13 was stopped unfinished). A subset of
# deploy/sanitize.sh's trees: every in-process test of core, proto, storage
# and server under ASan + LSan + UBSan (float-cast-overflow too), each
# libFuzzer target for $LOCUS_FUZZ_SECONDS (30) from its seeds, and the
# concurrency tests under ThreadSanitizer with its self-test (a deliberate
# race that must be reported). Not here, for time: the client programs and
# the integration tests, whose child processes deploy/sanitize.sh address
# covers by hand. Any report, crash or failing test fails the step.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)

# Integration tests start programs this subset does not build; the client
# library's tests are left to the full run for the same time reason.
ASAN_TARGETS=(
  locus_fuzz_seeds locus_frame_fuzzer locus_map_fuzzer locus_record_fuzzer
  core_scanner_model_test core_polygon_test core_locus_solver_plane_test
  core_locus_solver_fusion_test core_locus_solver_occlusion_test
  core_locus_solver_image_border_test core_locus_map_accumulator_test
  core_locus_solver_cancellation_test core_range_pyramid_test core_subimage_rect_test
  core_ground_footprint_test core_subimage_rect_overflow_test core_locus_solver_finite_cells_test
  proto_frame_conversion_test proto_map_request_conversion_test
  proto_elevation_map_conversion_test proto_subimage_conversion_test proto_field_limits_test
  storage_frame_store_test storage_rocksdb_frame_store_test storage_record_format_test
  storage_store_salvage_test
  server_image_queue_test server_image_queue_subimage_test server_map_request_limits_test
  server_terrain_map_service_test server_undecodable_messages_test
  server_field_violation_details_test server_map_budget_test server_auth_roles_test
  server_auth_ingest_sources_test server_auth_token_file_test
)
TSAN_TARGETS=(
  locus_tsan_frame_tally locus_tsan_absl_sync
  core_locus_solver_threads_test
  server_worker_pool_test server_work_tracker_test server_task_timer_test
  server_frame_listeners_test server_frame_cache_test server_map_watch_test
)

step() {
  local name=$1
  shift
  local start
  start=$(date +%s)
  echo "=== ci_sanitizers: $name"
  "$@"
  echo "=== ci_sanitizers: $name passed in $(($(date +%s) - start)) s"
}

step "ASan+UBSan tests" env LOCUS_SANITIZE_TARGETS="${ASAN_TARGETS[*]}" \
  "$ROOT/deploy/sanitize.sh" address
step "fuzzing" "$ROOT/deploy/fuzz.sh" "${LOCUS_FUZZ_SECONDS:-30}"
step "TSan tests" env LOCUS_SANITIZE_TARGETS="${TSAN_TARGETS[*]}" \
  "$ROOT/deploy/sanitize.sh" thread
