find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

add_library(locus_test_support INTERFACE)
target_include_directories(locus_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(locus_test_support INTERFACE GTest::gmock GTest::gtest_main)

# locus_add_test(NAME SOURCES... LIBS ...): one gtest binary registered with CTest.
function(locus_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE locus_test_support ${ARG_LIBS})
  if(LOCUS_SANITIZE STREQUAL "thread")
    # Abseil's synchronisation made visible to TSan (tests/tsan/README.md);
    # TSAN_OPTIONS (the suppressions) come from deploy/sanitizer_env.sh.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600 ENVIRONMENT "LD_PRELOAD=${LOCUS_TSAN_PRELOAD}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()
# Where the TSan tree's preloaded annotation library lands (tests/tsan).
set(LOCUS_TSAN_PRELOAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/tsan)
set(LOCUS_TSAN_PRELOAD ${LOCUS_TSAN_PRELOAD_DIR}/liblocus_tsan_absl_sync.so)

include(GoogleTest)
add_subdirectory(core)
add_subdirectory(program)
add_subdirectory(sensor_bridge)
add_subdirectory(eval)
add_subdirectory(tree)
if(NOT LOCUS_CORE_ONLY)
  add_subdirectory(deploy)
  add_subdirectory(proto)
  add_subdirectory(storage)
  add_subdirectory(server)
  add_subdirectory(client)
  add_subdirectory(integration)
  add_subdirectory(bench)
  # libFuzzer targets (LOCUS_FUZZ=ON) and the ThreadSanitizer self-test.
  if(LOCUS_FUZZ)
    add_subdirectory(fuzz)
  endif()
  if(LOCUS_SANITIZE STREQUAL "thread")
    add_subdirectory(tsan)
  endif()
endif()
