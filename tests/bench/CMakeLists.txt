# Benchmarks: built with the suite, run by hand (see the top README), not by CTest.
add_executable(locus_foothold_bench foothold_bench.cc)
target_link_libraries(locus_foothold_bench PRIVATE
  locus_server_lib locus_client locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_foothold_bench PRIVATE ${PROJECT_SOURCE_DIR})
# The foothold solver alone, in-process (core + sim only: builds without the server).
add_executable(locus_foothold_solver_bench foothold_solver_bench.cc)
target_link_libraries(locus_foothold_solver_bench PRIVATE locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_foothold_solver_bench PRIVATE ${PROJECT_SOURCE_DIR})
# The Image Queue Manager's preprocessing, all stages, one frame (core + sim only).
add_executable(locus_preprocess_bench preprocess_bench.cc)
target_link_libraries(locus_preprocess_bench PRIVATE locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_preprocess_bench PRIVATE ${PROJECT_SOURCE_DIR})

# The simulator's ray-casting cost per frame (core + sim only).
add_executable(locus_sim_frame_bench sim_frame_bench.cc)
target_link_libraries(locus_sim_frame_bench PRIVATE locus_sim benchmark::benchmark)
target_include_directories(locus_sim_frame_bench PRIVATE ${PROJECT_SOURCE_DIR})

# Ingest through gRPC into a locus-server child process with a RocksDB store:
# server RSS as frames accumulate (32 MB cache), and frames/s with synced writes.
add_executable(locus_ingest_bench ingest_bench.cc)
target_link_libraries(locus_ingest_bench PRIVATE
  locus_child_process locus_client locus_sim locus_core absl::time absl::strings)
target_include_directories(locus_ingest_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(locus_ingest_bench PRIVATE LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(locus_ingest_bench locus-server)

# The composite site map (20 m x 20 m at 5 cm from a 100-frame walk): Locus
# and the Kalman baseline, timed and scored against the simulator's truth.
add_executable(locus_site_map_bench site_map_bench.cc)
target_link_libraries(locus_site_map_bench PRIVATE
  locus_ltm_evaluation locus_baseline locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_site_map_bench PRIVATE ${PROJECT_SOURCE_DIR})

# The subimage query: one frame's rectangle, and the IQM's query over a walk.
add_executable(locus_subimage_bench subimage_bench.cc)
target_link_libraries(locus_subimage_bench PRIVATE
  locus_server_lib locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_subimage_bench PRIVATE ${PROJECT_SOURCE_DIR})

# A robot standing still: 1,500 / 2,000 frames of one spot in a locus-server
# child process (RocksDB, --cache_mb 32), then foothold maps: map time and
# server RSS (current and peak).
add_executable(locus_map_budget_bench map_budget_bench.cc)
target_link_libraries(locus_map_budget_bench PRIVATE
  locus_child_process locus_client locus_sim locus_core absl::time absl::strings)
target_include_directories(locus_map_budget_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(locus_map_budget_bench PRIVATE LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(locus_map_budget_bench locus-server)

# Soak: locus-load's foothold maps at a fixed rate while locus-bridge ingests
# at several times the scanner's rate, into a locus-server child process:
# server RSS, latency by interval, errors; exit 1 on an unintended error or
# RSS growth (tests/integration runs a short one).
add_executable(locus_soak soak.cc)
target_link_libraries(locus_soak PRIVATE locus_child_process locus_sim locus_server_lib absl::flags
  absl::flags_parse absl::time absl::strings)
target_include_directories(locus_soak PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(locus_soak PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_LOAD_PATH="$<TARGET_FILE:locus-load>")
add_dependencies(locus_soak locus-server locus-bridge locus-load)

# A digest of Locus maps over simulated walks (both policies, noise 0-10 cm):
# two builds printing the same lines make the same maps bit for bit.
add_executable(locus_map_digest map_digest.cc)
target_link_libraries(locus_map_digest PRIVATE locus_sim locus_core)
target_include_directories(locus_map_digest PRIVATE ${PROJECT_SOURCE_DIR})

# Ingest ack latency of rovers at the scanner's rate, without and with a
# saturating map load, map threads niced (the policy) and not, side by side
# (an in-process server; tests/server/rover_fleet.h makes the load).
add_executable(locus_ingest_fairness_bench ingest_fairness_bench.cc)
target_link_libraries(locus_ingest_fairness_bench PRIVATE
  locus_server_lib locus_server_test_util GTest::gtest absl::time absl::strings)
target_include_directories(locus_ingest_fairness_bench PRIVATE ${PROJECT_SOURCE_DIR})

# A foothold map's CPU time with 25, 200 and 2,000 frames of one walk stored
# (the walk again and again; the newest frames cover the region): the Image
# Queue Manager over a memory store, the server's map job in-process.
add_executable(locus_store_size_bench store_size_bench.cc)
target_link_libraries(locus_store_size_bench PRIVATE
  locus_server_lib locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_store_size_bench PRIVATE ${PROJECT_SOURCE_DIR})

# ms per Put on the PostgreSQL store with and without retention as the table
# grows (its own cluster, tests/support/postgres_cluster.sh).
if(LOCUS_POSTGRES)
  # A foothold map's candidates from the database (ListOver) or from the
  # replica's footprint index in memory: ms per query at N frames.
  add_executable(locus_postgres_list_over_bench postgres_list_over_bench.cc)
  target_link_libraries(locus_postgres_list_over_bench PRIVATE
    locus_server_lib locus_storage GTest::gtest PostgreSQL::PostgreSQL)
  target_include_directories(locus_postgres_list_over_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(locus_postgres_list_over_bench PRIVATE
    LOCUS_POSTGRES_CLUSTER_SCRIPT="${PROJECT_SOURCE_DIR}/tests/support/postgres_cluster.sh")
  add_executable(locus_postgres_retention_bench postgres_retention_bench.cc)
  target_link_libraries(locus_postgres_retention_bench PRIVATE
    locus_storage GTest::gtest PostgreSQL::PostgreSQL)
  target_include_directories(locus_postgres_retention_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(locus_postgres_retention_bench PRIVATE
    LOCUS_POSTGRES_CLUSTER_SCRIPT="${PROJECT_SOURCE_DIR}/tests/support/postgres_cluster.sh")
endif()

# A map's server compute time against its cells (100 to 1,000,000, at 2.5 cm)
# and against the frames that see it (1 to 100; with and without settling):
# the map job in-process over a memory store (docs/PERFORMANCE.md).
add_executable(locus_map_scaling_bench map_scaling_bench.cc)
target_link_libraries(locus_map_scaling_bench PRIVATE
  locus_server_lib locus_sim locus_core benchmark::benchmark)
target_include_directories(locus_map_scaling_bench PRIVATE ${PROJECT_SOURCE_DIR})
