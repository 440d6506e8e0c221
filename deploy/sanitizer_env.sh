# Sourced: `. deploy/sanitizer_env.sh address|thread REPORT_DIR` exports the
# sanitizer options deploy/sanitize.sh runs a tree's tests with (source it
# too to run one test of build-asan/ or build-tsan/ by hand). Each report
# goes to REPORT_DIR/<kind>.<program>.<pid>, the program's output aside, so
# a report in a child process a test does not read still fails the step.
_locus_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
_locus_log="log_path=$2/${1}:log_exe_name=1"
case "$1" in
  address)
    # LeakSanitizer is on (ASan's default on Linux); its suppressions name
    # library frames only (tests/asan/lsan_suppressions.txt says why each).
    export ASAN_OPTIONS="$_locus_log:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=0"
    export LSAN_OPTIONS="suppressions=$_locus_root/tests/asan/lsan_suppressions.txt:print_suppressions=0"
    # -fno-sanitize-recover already ends the process at the first report.
    export UBSAN_OPTIONS="$_locus_log:print_stacktrace=1:halt_on_error=1"
    ;;
  thread)
    export TSAN_OPTIONS="$_locus_log:suppressions=$_locus_root/tests/tsan/suppressions.txt:second_deadlock_stack=1:history_size=4"
    ;;
  *)
    echo "deploy/sanitizer_env.sh: address or thread, got '$1'" >&2
    return 2
    ;;
esac
unset _locus_root _locus_log
