# The ThreadSanitizer tree's support (LOCUS_SANITIZE=thread): the Abseil
# annotation library preloaded into every test, and the proof that the job
# reports a race in Locus code and nothing on its race-free twin. README.md.

# Not instrumented itself: it only calls the TSan runtime of the program.
add_library(locus_tsan_absl_sync SHARED absl_sync_annotations.cc)
target_compile_options(locus_tsan_absl_sync PRIVATE -fno-sanitize=all)
target_link_options(locus_tsan_absl_sync PRIVATE -fno-sanitize=all)
target_link_libraries(locus_tsan_absl_sync PRIVATE absl::synchronization ${CMAKE_DL_LIBS})
set_target_properties(locus_tsan_absl_sync PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${LOCUS_TSAN_PRELOAD_DIR})

add_executable(locus_tsan_frame_tally frame_tally_race.cc)
target_link_libraries(locus_tsan_frame_tally PRIVATE locus_server_lib)
add_dependencies(locus_tsan_frame_tally locus_tsan_absl_sync)

# TSAN_OPTIONS (suppressions.txt) come from deploy/sanitizer_env.sh, as for
# every test of the tree: the proof holds under the suppressions CI uses.
# These two read the report, so theirs goes to stderr, not to the report
# directory (a later log_path overrides the first).
# Labelled with their target, as every test (tests/CMakeLists.txt).
set(_tsan_env ENVIRONMENT "LD_PRELOAD=${LOCUS_TSAN_PRELOAD}"
              ENVIRONMENT_MODIFICATION "TSAN_OPTIONS=string_append::log_path=stderr"
              LABELS locus_tsan_frame_tally)
# Passes only when TSan reports the race, in FrameTally::CountStored (an
# inlined frame is printed as CountStored, at its file and line).
add_test(NAME locus_tsan_reports_deliberate_race COMMAND locus_tsan_frame_tally --racy)
set_tests_properties(locus_tsan_reports_deliberate_race PROPERTIES ${_tsan_env}
  PASS_REGULAR_EXPRESSION "WARNING: ThreadSanitizer: data race.*CountStored[^\n]*frame_tally_race.cc")
# The same program without the race: any TSan report fails it (exit 66 too).
add_test(NAME locus_tsan_silent_on_race_free_twin COMMAND locus_tsan_frame_tally)
set_tests_properties(locus_tsan_silent_on_race_free_twin PROPERTIES ${_tsan_env}
  FAIL_REGULAR_EXPRESSION "ThreadSanitizer")

# The same proof through gRPC's callback machinery (reactor_race.cc): a
# Locus reactor's race is reported under the gRPC suppressions. It has no
# silent twin: a race-free reactor still gets one report, gRPC's hand-off
# from the thread that finishes a call to the one that runs OnDone, which
# goes through libgrpc's atomics (README.md, "What TSan cannot see").
# Both of the race's accesses are in Count, so the summary line names it.
add_executable(locus_tsan_reactor reactor_race.cc)
target_link_libraries(locus_tsan_reactor PRIVATE locus_server_lib)
add_dependencies(locus_tsan_reactor locus_tsan_absl_sync)
set(_tsan_reactor_env ENVIRONMENT "LD_PRELOAD=${LOCUS_TSAN_PRELOAD}"
                      ENVIRONMENT_MODIFICATION "TSAN_OPTIONS=string_append::log_path=stderr"
                      LABELS locus_tsan_reactor)
add_test(NAME locus_tsan_reports_reactor_race COMMAND locus_tsan_reactor --racy)
set_tests_properties(locus_tsan_reports_reactor_race PROPERTIES ${_tsan_reactor_env}
  PASS_REGULAR_EXPRESSION "SUMMARY: ThreadSanitizer: data race [^\n]*reactor_race.cc:[0-9]+:[0-9]+ in Count")
