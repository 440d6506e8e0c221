# What `cmake --install` puts under the prefix, and the CMake package an
# outside project finds with find_package(Locus) (tests/deploy: a consumer
# built against an installed tree):
#
#   bin/                    every program (component Runtime)
#   lib/systemd/system/     the systemd units of deploy/systemd (Runtime)
#   lib/liblocus_*.a        every library (Development)
#   include/locus/          their headers as the tree includes them:
#                           core/pose.h, client/terrain_map_client.h,
#                           locus/v1/frame.pb.h, ... (Development)
#   share/locus/proto/      the .proto files, locus/v1 and google/rpc (Development)
#   lib/cmake/Locus/        LocusConfig.cmake: targets Locus::<name>, named
#                           after the library less locus_ and _lib
#                           (locus_core -> Locus::core, locus_server_lib ->
#                           Locus::server) (Development)
#
# The programs and libraries are collected from the product folders, so a
# new one is installed without a line here. CPack (cmake/LocusPackaging.cmake)
# makes one .deb per component.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Installing (and CPack, which installs first) takes the tree as built and
# builds nothing itself: build, then install (`cmake --build build &&
# cmake --install build`); a program not built yet fails the install.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

set(LOCUS_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/locus)
set(LOCUS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/Locus)
set(LOCUS_PRODUCT_DIRS core program proto storage server client sensor_bridge)

# The targets defined in `dirs` and every folder below them.
function(locus_targets_in out)
  set(targets)
  foreach(dir ${ARGN})
    get_property(here DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    get_property(below DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    list(APPEND targets ${here})
    if(below)
      locus_targets_in(below_targets ${below})
      list(APPEND targets ${below_targets})
    endif()
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

locus_targets_in(_locus_targets ${LOCUS_PRODUCT_DIRS})
set(_locus_programs)
set(_locus_libraries)
foreach(target ${_locus_targets})
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    list(APPEND _locus_programs ${target})
  elseif(type STREQUAL "STATIC_LIBRARY")
    list(APPEND _locus_libraries ${target})
    string(REGEX REPLACE "^locus_" "" export_name ${target})
    string(REGEX REPLACE "_lib$" "" export_name ${export_name})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  endif()
endforeach()

install(TARGETS ${_locus_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
install(TARGETS ${_locus_libraries} EXPORT LocusTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development
        INCLUDES DESTINATION ${LOCUS_INSTALL_INCLUDEDIR})
install(FILES deploy/systemd/locus-server.service deploy/systemd/locus-bridge.service
        DESTINATION lib/systemd/system COMPONENT Runtime)

foreach(dir ${LOCUS_PRODUCT_DIRS})
  install(DIRECTORY ${dir}/ DESTINATION ${LOCUS_INSTALL_INCLUDEDIR}/${dir} COMPONENT Development
          FILES_MATCHING PATTERN "*.h"
          PATTERN "python" EXCLUDE PATTERN "google" EXCLUDE PATTERN "locus" EXCLUDE)
endforeach()
# The generated messages and stubs (locus/v1/*.pb.h, google/rpc/*.pb.h).
install(DIRECTORY ${PROJECT_BINARY_DIR}/proto/ DESTINATION ${LOCUS_INSTALL_INCLUDEDIR}
        COMPONENT Development
        FILES_MATCHING PATTERN "*.pb.h" PATTERN "CMakeFiles" EXCLUDE)
install(DIRECTORY proto/ DESTINATION ${CMAKE_INSTALL_DATADIR}/locus/proto COMPONENT Development
        FILES_MATCHING PATTERN "*.proto" PATTERN "buf.yaml")

install(EXPORT LocusTargets NAMESPACE Locus:: DESTINATION ${LOCUS_INSTALL_CMAKEDIR}
        COMPONENT Development)
get_property(LOCUS_FIND_DEPENDENCIES GLOBAL PROPERTY LOCUS_FIND_DEPENDENCIES)
configure_package_config_file(cmake/LocusConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/LocusConfig.cmake
                              INSTALL_DESTINATION ${LOCUS_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/LocusConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/LocusConfig.cmake ${PROJECT_BINARY_DIR}/LocusConfigVersion.cmake
        DESTINATION ${LOCUS_INSTALL_CMAKEDIR} COMPONENT Development)
