# What every Locus program shares: the command line (Abseil flags, --help,
# --version, --flagfile), the version and git revision, and logging. Abseil,
# spdlog and fmt only, so it builds with LOCUS_CORE_ONLY too.
locus_find_package(spdlog CONFIG)

# The git revision, read at build time (not only at configure time) so a
# rebuild after a commit reports the new one; "unknown" outside a git
# checkout (a source tarball) or without git. -DLOCUS_GIT_REVISION=REV sets
# it by hand (a distribution's build).
set(LOCUS_GIT_REVISION "" CACHE STRING "Git revision reported by --version; empty: ask git")
set(LOCUS_REVISION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/program/git_revision.h)
add_custom_target(locus_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${LOCUS_REVISION_HEADER}
          -DOVERRIDE=${LOCUS_GIT_REVISION} -P ${PROJECT_SOURCE_DIR}/cmake/LocusGitRevision.cmake
  BYPRODUCTS ${LOCUS_REVISION_HEADER}
  COMMENT "git revision for --version"
  VERBATIM)
configure_file(version_number.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/program/version_number.h @ONLY)

add_library(locus_program STATIC command_line.cc log_rate_limit.cc logging.cc phase_log.cc
                             version.cc)
add_dependencies(locus_program locus_git_revision)
target_include_directories(locus_program
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(locus_program
  PUBLIC absl::status absl::statusor absl::strings absl::flags absl::flat_hash_map
         absl::synchronization absl::time
         spdlog::spdlog Threads::Threads
  PRIVATE absl::flags_parse absl::flags_reflection absl::str_format)

# gRPC's log through the program's (program/grpc_log.h); not in the
# core-only build, which has no gRPC.
if(NOT LOCUS_CORE_ONLY)
  add_library(locus_program_grpc STATIC grpc_log.cc)
  target_link_libraries(locus_program_grpc PUBLIC locus_program PRIVATE gRPC::gpr)
endif()
