# Sanitizer and fuzzing builds (deploy/sanitize.sh configures them;
# tests/README.md says which runs where).
#
#   -DLOCUS_SANITIZE=address,undefined  AddressSanitizer (+ LeakSanitizer) and
#       UndefinedBehaviorSanitizer with float-cast-overflow; the first report
#       aborts the process, so a report fails its test.
#   -DLOCUS_SANITIZE=thread             ThreadSanitizer (build only the
#       concurrency tests: see deploy/sanitize.sh thread).
#   -DLOCUS_FUZZ=ON                     the libFuzzer targets of tests/fuzz/ (clang
#       only): every library also gets -fsanitize=fuzzer-no-link (coverage
#       counters), so the fuzz targets link the same objects as the tests.
#
# The flags apply to every target of the tree, Locus libraries included; the
# Debian libraries (gRPC, protobuf, Abseil, OpenCV, RocksDB) stay as packaged,
# uninstrumented. Build type RelWithDebInfo is the intended one: -O1 and line
# tables only (file:line in every stack, at a fraction of -g's compile and
# link time) are put after its -O2 -g, and the last flag wins.

set(LOCUS_SANITIZE "" CACHE STRING
    "Sanitizers for every Locus target: empty, address,undefined or thread")
option(LOCUS_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies address,undefined)"
       OFF)

if(LOCUS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LOCUS_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  if(LOCUS_SANITIZE STREQUAL "")
    set(LOCUS_SANITIZE "address,undefined" CACHE STRING "" FORCE)
  endif()
  if(LOCUS_SANITIZE STREQUAL "thread")
    message(FATAL_ERROR "LOCUS_FUZZ runs under address,undefined, not thread")
  endif()
endif()

if(NOT LOCUS_SANITIZE STREQUAL "")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(_locus_sanitize_flags -fno-omit-frame-pointer -O1 -gline-tables-only)
  else()
    set(_locus_sanitize_flags -fno-omit-frame-pointer -O1 -g1)
  endif()
  if(LOCUS_SANITIZE STREQUAL "address,undefined")
    # float-cast-overflow is in clang's "undefined" but not in gcc's: named
    # for both. No recovery: a report is the end of the process.
    list(APPEND _locus_sanitize_flags
         -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
  elseif(LOCUS_SANITIZE STREQUAL "thread")
    list(APPEND _locus_sanitize_flags -fsanitize=thread)
  else()
    message(FATAL_ERROR "LOCUS_SANITIZE: address,undefined or thread, got '${LOCUS_SANITIZE}'")
  endif()
  add_compile_options(${_locus_sanitize_flags})
  add_link_options(${_locus_sanitize_flags})
  if(LOCUS_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
    add_link_options(-fsanitize=fuzzer-no-link)
  endif()
  message(STATUS "Locus sanitizers: ${LOCUS_SANITIZE} (fuzz targets: ${LOCUS_FUZZ})")
endif()

# -DLOCUS_BUILD_SET="t1;t2;...": one target, locus_build_set, that depends on
# those, so that `cmake --build --target locus_build_set -j N` builds them
# side by side. A `--target t1 t2 ...` list does not: the Makefile
# generator's top Makefile is .NOTPARALLEL, so the targets of a list are
# built one after the other, and a test target of one source file keeps one
# core busy of N. deploy/sanitize.sh builds its target lists so.
set(LOCUS_BUILD_SET "" CACHE STRING "The targets locus_build_set depends on (deploy/sanitize.sh)")
if(NOT LOCUS_BUILD_SET STREQUAL "")
  add_custom_target(locus_build_set)
  add_dependencies(locus_build_set ${LOCUS_BUILD_SET})
endif()
