# locus-load: load tests of map-request throughput, on the client library's
# channel and gRPC's callback API.
add_library(locus_load_lib STATIC latency_recorder.cc load_report.cc load_runner.cc
                                  map_request_mix.cc)
target_link_libraries(locus_load_lib PUBLIC locus_client locus_core absl::status
                                            absl::statusor absl::synchronization absl::time)

add_executable(locus-load main_load.cc)
target_link_libraries(locus-load PRIVATE locus_load_lib locus_program_flags absl::flags
                                         absl::flags_parse
                                         absl::flags_usage)
