# Real hardware: the ScannerDriver interface, the raw TCP frame format and
# its driver (core only: POSIX sockets, no gRPC), and locus-scanner-emulator,
# an acquisition unit emulated from the simulator.
add_library(locus_device STATIC raw_scan.cc raw_scan_format.cc tcp_scanner_driver.cc)
target_include_directories(locus_device PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locus_device PUBLIC
  locus_core Eigen3::Eigen absl::status absl::statusor absl::strings absl::time)

add_executable(locus-scanner-emulator emulator_main.cc)
target_link_libraries(locus-scanner-emulator PRIVATE locus_device locus_sim locus_sim_dem locus_program
                                                     absl::flags)
