cmake_minimum_required(VERSION 3.25)
project(locus VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)

option(LOCUS_BUILD_TESTS "Build the test suite and benchmarks" ON)
# LOCUS_CORE_ONLY=ON builds core/, the simulator and their tests without gRPC,
# protobuf or RocksDB: the build itself proves the core never sees the transport.
option(LOCUS_CORE_ONLY "Build only core/, the simulator and their tests" OFF)
# LOCUS_SANITIZE (address,undefined | thread) and LOCUS_FUZZ: cmake/LocusSanitizers.cmake.
include(cmake/LocusSanitizers.cmake)

# locus_find_package: find_package(... REQUIRED), and the same call recorded
# for the installed LocusConfig.cmake (cmake/LocusInstall.cmake).
include(cmake/LocusFindPackage.cmake)
locus_find_package(Eigen3 3.4 NO_MODULE)
locus_find_package(OpenCV 4 COMPONENTS core imgproc imgcodecs)
locus_find_package(absl)
locus_find_package(Threads)
if(NOT LOCUS_CORE_ONLY)
  locus_find_package(Protobuf)
  locus_find_package(gRPC CONFIG)
  locus_find_package(RocksDB CONFIG)
  # The PostgreSQL + PostGIS frame store (storage/postgres_frame_store.h):
  # on when libpq is found, so the rest builds without it.
  find_package(PostgreSQL QUIET)
  option(LOCUS_POSTGRES "Build the PostgreSQL frame store (needs libpq)" ${PostgreSQL_FOUND})
  if(LOCUS_POSTGRES)
    locus_find_package(PostgreSQL)
  endif()
endif()

add_subdirectory(core)
# program/: the command line, version and logging that every program shares.
add_subdirectory(program)
# sensor_bridge/ holds the simulator (core only) as well as the bridge program.
add_subdirectory(sensor_bridge)
if(NOT LOCUS_CORE_ONLY)
  add_subdirectory(proto)
  add_subdirectory(storage)
  add_subdirectory(client)
  add_subdirectory(server)
endif()

if(NOT LOCUS_CORE_ONLY)
  include(cmake/LocusInstall.cmake)
  include(cmake/LocusPackaging.cmake)
endif()

if(LOCUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
