# libFuzzer targets (LOCUS_FUZZ=ON, clang): README.md. Every library of the
# tree is already compiled with -fsanitize=fuzzer-no-link,address,undefined
# (cmake/LocusSanitizers.cmake); a fuzz target links libFuzzer's main.

add_executable(locus_fuzz_seeds seed_writer.cc)
target_include_directories(locus_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(locus_fuzz_seeds PRIVATE locus_server_test_util locus_storage locus_device)
add_test(NAME fuzz_write_seeds COMMAND locus_fuzz_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set_tests_properties(fuzz_write_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds LABELS locus_fuzz_seeds)

foreach(corpus frame map record raw_scan)
  set(target locus_${corpus}_fuzzer)
  add_executable(${target} ${corpus}_fuzzer.cc)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  # Each seed run once (-runs=0 runs the corpus and stops): a seed that
  # crashes fails the suite too, before any timed fuzzing.
  add_test(NAME fuzz_${corpus}_seeds
           COMMAND ${target} -runs=0 ${CMAKE_CURRENT_BINARY_DIR}/seeds/${corpus})
  # Labelled with the target, as every test (tests/CMakeLists.txt).
  set_tests_properties(fuzz_${corpus}_seeds PROPERTIES FIXTURES_REQUIRED fuzz_seeds
                                                       LABELS ${target})
endforeach()
target_link_libraries(locus_frame_fuzzer PRIVATE locus_server_lib)
target_link_libraries(locus_map_fuzzer PRIVATE locus_server_lib locus_sim)
target_link_libraries(locus_record_fuzzer PRIVATE locus_storage)
target_link_libraries(locus_raw_scan_fuzzer PRIVATE locus_device)
