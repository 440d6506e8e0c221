# CPack: `cpack -G DEB` in the build tree (tests/deploy/deb_package_test.sh)
# makes two Debian packages from the install components of
# cmake/LocusInstall.cmake:
#   locus      the programs and the systemd units (/usr/bin, /usr/lib/systemd/system);
#              its Depends computed by dpkg-shlibdeps from the programs
#   locus-dev  the libraries, headers, .proto files and the CMake package
set(CPACK_PACKAGE_NAME locus)
set(CPACK_PACKAGE_VENDOR "Locus")
set(CPACK_PACKAGE_CONTACT "Locus maintainers <locus-maintainers@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Terrain map server for walking robots (Locus method)")
set(CPACK_PACKAGE_HOMEPAGE_URL "https://localhost/locus")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_COMPONENTS_ALL Runtime Development)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME locus)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "locus-server, locus-bridge, locus-console, locus-load, locus-planner, locus-store and the systemd units of the server and the bridge")

set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME locus-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
# The Debian packages whose CMake configs LocusConfig.cmake finds (the
# libraries are static: their users link these).
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
    "libeigen3-dev, libopencv-dev, libabsl-dev, libprotobuf-dev, libgrpc++-dev, protobuf-compiler-grpc, librocksdb-dev, libgdal-dev, libssl-dev")
if(LOCUS_POSTGRES)
  string(APPEND CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS ", libpq-dev")
endif()
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION
    "Static libraries, headers, .proto files and the CMake package (find_package(Locus)) of Locus")

include(CPack)
