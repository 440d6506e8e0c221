find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

add_library(locus_test_support INTERFACE)
target_include_directories(locus_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(locus_test_support INTERFACE GTest::gmock GTest::gtest_main)

# locus_add_test(NAME SOURCES ... LIBS ... [POSTGRES]): a gtest binary, each
# test a CTest test. POSTGRES: the tests use a real PostgreSQL cluster
# (tests/support/test_postgres.h), the one the `postgres` fixture starts.
function(locus_add_test name)
  cmake_parse_arguments(ARG "POSTGRES" "POSTGRES_TESTS" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE locus_test_support ${ARG_LIBS})
  set(environment "")
  set(fixtures "")
  if(ARG_POSTGRES AND LOCUS_POSTGRES)
    target_link_libraries(${name} PRIVATE PostgreSQL::PostgreSQL)
    target_compile_definitions(${name} PRIVATE LOCUS_HAVE_POSTGRES=1
      LOCUS_POSTGRES_CLUSTER_SCRIPT="${LOCUS_POSTGRES_CLUSTER_SCRIPT}")
    set(environment "LOCUS_TEST_POSTGRES_DIR=${LOCUS_TEST_POSTGRES_DIR}")
    set(fixtures FIXTURES_REQUIRED postgres)
  endif()
  # Each test is labelled with its target: deploy/sanitize.sh runs only the
  # tests of the targets it built (ctest -L) when given a target list.
  if(LOCUS_SANITIZE STREQUAL "thread")
    # Abseil's synchronisation made visible to TSan (tests/tsan/README.md);
    # TSAN_OPTIONS (the suppressions) come from deploy/sanitizer_env.sh.
    list(APPEND environment "LD_PRELOAD=${LOCUS_TSAN_PRELOAD}")
  endif()
  if(environment)
    string(REPLACE ";" "\\;" environment "${environment}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600 LABELS ${name} ENVIRONMENT "${environment}"
                                    ${fixtures})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${name})
  endif()
  if(ARG_POSTGRES AND LOCUS_POSTGRES)
    # `ctest -L POSTGRES`: the tests that use the cluster (all of the
    # binary's, or those whose names match POSTGRES_TESTS in a binary that
    # runs each test on every back end). Not through PROPERTIES above:
    # CMake 3.25 hands them to the discovery step as a flat list, so a
    # second label ("LABELS name;POSTGRES") becomes a property name and is
    # lost. CTest reads this file after the one the discovery wrote, which
    # sets ${name}_TESTS to the tests it found.
    if(NOT ARG_POSTGRES_TESTS)
      set(ARG_POSTGRES_TESTS ".")
    endif()
    set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_postgres_label.cmake)
    file(WRITE ${labels_file}
         "foreach(test IN LISTS ${name}_TESTS)\n"
         "  if(test MATCHES [==[${ARG_POSTGRES_TESTS}]==])\n"
         "    set_tests_properties(\${test} PROPERTIES LABELS \"${name};POSTGRES\")\n"
         "  endif()\n"
         "endforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
  endif()
endfunction()

# The PostgreSQL cluster of the POSTGRES tests: started once before the first
# of them, stopped (and removed) after the last, by CTest's fixture. A short
# path under /tmp: the server's socket is in it.
if(LOCUS_POSTGRES)
  set(LOCUS_POSTGRES_CLUSTER_SCRIPT ${PROJECT_SOURCE_DIR}/tests/support/postgres_cluster.sh)
  string(MD5 build_hash "${CMAKE_BINARY_DIR}")
  string(SUBSTRING "${build_hash}" 0 10 build_hash)
  set(LOCUS_TEST_POSTGRES_DIR /tmp/locus-test-pg-${build_hash})
  add_test(NAME postgres_cluster_start
           COMMAND ${LOCUS_POSTGRES_CLUSTER_SCRIPT} start ${LOCUS_TEST_POSTGRES_DIR})
  add_test(NAME postgres_cluster_stop
           COMMAND ${LOCUS_POSTGRES_CLUSTER_SCRIPT} stop ${LOCUS_TEST_POSTGRES_DIR})
  set_tests_properties(postgres_cluster_start PROPERTIES FIXTURES_SETUP postgres)
  set_tests_properties(postgres_cluster_stop PROPERTIES FIXTURES_CLEANUP postgres)
endif()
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
