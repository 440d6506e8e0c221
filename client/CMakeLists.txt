# The C++ client library and the programs its users run.
add_library(locus_client STATIC
  command_line.cc
  console_stats.cc
  elevation_map_reply.cc
  elevation_map_watch.cc
  file_output.cc
  frame_uploader.cc
  internal/map_annotation.cc
  map_json.cc
  map_rendering.cc
  subimage_rendering.cc
  map_request_builder.cc
  status_conversion.cc
  terminal_map_view.cc
  terrain_map_client.cc)
target_link_libraries(locus_client
  PUBLIC locus_proto locus_core gRPC::grpc++ opencv_core opencv_imgproc
         absl::status absl::statusor absl::strings absl::str_format absl::time
         absl::flags absl::flags_reflection Threads::Threads
  PRIVATE opencv_imgcodecs)

# GIS export, apart so that only the programs that write GeoTIFFs link GDAL
# (public: its readers, the tests, use GDAL too).
find_package(GDAL CONFIG REQUIRED)
add_library(locus_client_geotiff STATIC geotiff_export.cc)
target_link_libraries(locus_client_geotiff PUBLIC locus_core absl::status Eigen3::Eigen GDAL::GDAL
                                           PRIVATE absl::strings absl::str_format)

add_executable(locus-console main_console.cc console_map_output.cc)
target_link_libraries(locus-console PRIVATE locus_client locus_client_geotiff absl::flags
                                            absl::flags_parse absl::flags_usage)
install(TARGETS locus-console RUNTIME DESTINATION bin)
add_subdirectory(load)
add_subdirectory(planner)
add_subdirectory(python)
