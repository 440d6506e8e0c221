# The C++ client library: calls and their results as core types.
add_library(locus_client STATIC
  client_credentials.cc
  elevation_map_reply.cc
  elevation_map_watch.cc
  frame_uploader.cc
  json_string.cc
  map_pushback.cc
  status_conversion.cc
  terrain_map_client.cc)
target_link_libraries(locus_client
  PUBLIC locus_proto locus_proto_grpc locus_core gRPC::grpc++
         absl::status absl::statusor absl::strings absl::str_format absl::time Threads::Threads)

# What the programs (console, bridge, load, planner) share on their command
# lines: flag checks and exit codes, the connection flags, the map flags ->
# MapRequest.
add_library(locus_program_flags STATIC command_line.cc map_request_builder.cc)
target_link_libraries(locus_program_flags
  PUBLIC locus_client locus_program locus_proto absl::status absl::statusor absl::strings
         absl::flags
  PRIVATE locus_program_grpc)

# What the console shows and writes (pictures, JSON, terminal view, the
# map flags), apart from the library so that planners and the bridge do not
# carry it.
add_library(locus_console STATIC
  compensation_plot.cc
  console_map_output.cc
  console_stats.cc
  file_output.cc
  internal/map_annotation.cc
  map_json.cc
  map_rendering.cc
  subimage_rendering.cc
  terminal_map_view.cc)
target_link_libraries(locus_console
  PUBLIC locus_client locus_client_geotiff locus_program_flags locus_proto locus_core opencv_core opencv_imgproc
         absl::status absl::statusor absl::strings absl::str_format absl::time
  PRIVATE opencv_imgcodecs)

# GIS export, apart so that only the programs that write GeoTIFFs link GDAL
# (public: its readers, the tests, use GDAL too).
locus_find_package(GDAL CONFIG)
add_library(locus_client_geotiff STATIC geotiff_export.cc)
target_link_libraries(locus_client_geotiff PUBLIC locus_core absl::status Eigen3::Eigen GDAL::GDAL
                                           PRIVATE absl::strings absl::str_format)

add_executable(locus-console main_console.cc)
target_link_libraries(locus-console PRIVATE locus_console absl::flags absl::flags_parse
                                            absl::flags_usage)
add_subdirectory(calibrate)
add_subdirectory(load)
add_subdirectory(planner)
add_subdirectory(python)
