# The Perception Imaging Manager program: frames from a source, triggered by
# the walking system or a period, spooled, streamed to the server with acks
# and retries.
find_package(ZLIB REQUIRED)  # the spool files' checksums
add_library(locus_bridge_lib STATIC
  acquisition_trigger.cc
  bridge_run.cc
  delivery_progress.cc
  device_frame_source.cc
  frame_delivery.cc
  frame_log.cc
  frame_source.cc
  frame_spool.cc
  internal/spool_files.cc
  log_frame_source.cc
  png_dataset.cc
  png_frame_source.cc
  recording_frame_source.cc
  server_calibration.cc
  sim_frame_source.cc
  stoppable_thread.cc
  trigger_socket.cc)
target_include_directories(locus_bridge_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locus_bridge_lib PUBLIC
  locus_client locus_device locus_sim locus_sim_dem locus_proto locus_core locus_program gRPC::grpc++
  opencv_core opencv_imgcodecs absl::status absl::statusor absl::strings absl::str_format
  absl::synchronization absl::time ZLIB::ZLIB Threads::Threads)

# The source flags are the program's (source_flags.h), not the library's.
add_executable(locus-bridge main.cc source_flags.cc)
target_link_libraries(locus-bridge PRIVATE locus_bridge_lib locus_program_flags absl::flags
                                           absl::flags_parse
                                           absl::flags_usage)

# locus-calibrate: scanner-to-body calibration from the legs on the
# simulator's robot (client/calibrate: the detector and the fit).
add_executable(locus-calibrate calibrate_main.cc)
target_link_libraries(locus-calibrate PRIVATE locus_leg_calibration locus_sim locus_client
                                              locus_program_flags locus_proto absl::flags
                                              absl::flags_parse absl::flags_usage absl::str_format
                                              absl::time)
