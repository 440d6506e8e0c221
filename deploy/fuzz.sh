#!/usr/bin/env bash
# deploy/fuzz.sh [SECONDS]: runs each libFuzzer target of tests/fuzz for
# SECONDS (default $LOCUS_FUZZ_SECONDS or 60) from its seeds, one after the
# other, and fails on any crash, leak, timeout or sanitizer report. Uses the
# fuzz targets of build-asan/ (deploy/sanitize.sh address builds them).
# Each target's corpus grows in $BUILD/fuzz-corpus/<target> (kept between
# runs on one machine); a crashing input is saved as
# $BUILD/fuzz-artifacts/<target>-crash-* and its report printed. Prints the
# executions each target made.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${LOCUS_ASAN_BUILD_DIR:-$ROOT/build-asan}
SECONDS_EACH=${1:-${LOCUS_FUZZ_SECONDS:-60}}
FUZZ_BIN="$BUILD_DIR/tests/fuzz"
TARGETS=(frame map record raw_scan)

for target in "${TARGETS[@]}"; do
  [ -x "$FUZZ_BIN/locus_${target}_fuzzer" ] ||
    { echo "deploy/fuzz.sh: $FUZZ_BIN/locus_${target}_fuzzer missing: run deploy/sanitize.sh address"; exit 1; }
done

SEEDS="$BUILD_DIR/fuzz-seeds"
rm -rf "$SEEDS"
"$FUZZ_BIN/locus_fuzz_seeds" "$SEEDS"
ARTIFACTS="$BUILD_DIR/fuzz-artifacts"
mkdir -p "$ARTIFACTS"

# Leaks are on (ASan's LeakSanitizer, checked by libFuzzer after an input
# that allocated more than it freed); no suppressions: the targets start no
# gRPC. UBSan reports abort (-fno-sanitize-recover), which libFuzzer counts
# as a crash.
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

status=0
summary=()
for target in "${TARGETS[@]}"; do
  corpus="$BUILD_DIR/fuzz-corpus/$target"
  mkdir -p "$corpus"
  log="$BUILD_DIR/fuzz-$target.log"
  start=$(date +%s)
  # -timeout: an input slower than 10 s is a hang; -rss_limit_mb bounds a
  # decoder that allocates on a length it has not checked. The seeds are
  # read but not written to (only the first corpus dir grows).
  if "$FUZZ_BIN/locus_${target}_fuzzer" "$corpus" "$SEEDS/$target" \
      -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2560 \
      -print_final_stats=1 -artifact_prefix="$ARTIFACTS/$target-" > "$log" 2>&1; then
    result=ok
  else
    result="FAILED (exit $?)"
    status=1
    echo "=== locus_${target}_fuzzer: $result; the end of $log:"
    tail -n 60 "$log"
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  summary+=("locus_${target}_fuzzer: ${runs:-?} executions in $(( $(date +%s) - start )) s (${rate:-?}/s), corpus $(find "$corpus" -type f | wc -l) inputs: $result")
done
printf '%s\n' "${summary[@]}"
exit $status
