# cmake -DSOURCE_DIR=... -DOUTPUT=.../git_revision.h [-DOVERRIDE=REV] -P LocusGitRevision.cmake
# Writes LOCUS_GIT_REVISION (the short commit id, "-dirty" with local
# changes; "unknown" without git or outside a checkout, as in a source
# tarball) into OUTPUT, touching it only when it changes so that only
# program/version.cc recompiles.
set(revision "${OVERRIDE}")
if(revision STREQUAL "")
  set(revision "unknown")
  find_package(Git QUIET)
  if(GIT_FOUND AND EXISTS "${SOURCE_DIR}/.git")
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} describe --always --dirty --abbrev=12
                    OUTPUT_VARIABLE described OUTPUT_STRIP_TRAILING_WHITESPACE
                    RESULT_VARIABLE failed ERROR_QUIET)
    if(NOT failed AND NOT described STREQUAL "")
      set(revision "${described}")
    endif()
  endif()
endif()
set(content "// Written at build time by cmake/LocusGitRevision.cmake.\n#define LOCUS_GIT_REVISION \"${revision}\"\n")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUTPUT}" "${content}")
endif()
