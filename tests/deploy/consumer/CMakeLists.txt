# An outside project built against an installed Locus: find_package(Locus)
# and one program on the client library (tests/deploy/install_consumer_test.sh).
cmake_minimum_required(VERSION 3.25)
project(locus_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Locus 0.1 REQUIRED)

add_executable(locus_consumer locus_consumer.cc)
target_link_libraries(locus_consumer PRIVATE Locus::client Locus::core)
