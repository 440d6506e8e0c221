# Benchmarks: built with the suite, run by hand (see the top README), not by CTest.
add_executable(locus_foothold_bench foothold_bench.cc)
target_link_libraries(locus_foothold_bench PRIVATE
  locus_server_lib locus_client locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_foothold_bench PRIVATE ${PROJECT_SOURCE_DIR})
# The Image Queue Manager's preprocessing, all stages, one frame (core + sim only).
add_executable(locus_preprocess_bench preprocess_bench.cc)
target_link_libraries(locus_preprocess_bench PRIVATE locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_preprocess_bench PRIVATE ${PROJECT_SOURCE_DIR})

# The simulator's ray-casting cost per frame (core + sim only).
add_executable(locus_sim_frame_bench sim_frame_bench.cc)
target_link_libraries(locus_sim_frame_bench PRIVATE locus_sim benchmark::benchmark)
target_include_directories(locus_sim_frame_bench PRIVATE ${PROJECT_SOURCE_DIR})
