locus_add_test(integration_end_to_end_test
  SOURCES end_to_end_test.cc child_process.cc
  LIBS locus_client locus_client_geotiff locus_sim locus_core opencv_imgcodecs
       absl::time absl::strings)
target_compile_definitions(integration_end_to_end_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_CONSOLE_PATH="$<TARGET_FILE:locus-console>")
add_dependencies(integration_end_to_end_test locus-server locus-bridge locus-console)

# Subimaging's data reduction: the real server in-process, the real client.
locus_add_test(integration_subimage_data_reduction_test
  SOURCES subimage_data_reduction_test.cc
  LIBS locus_server_lib locus_server_test_util locus_client locus_sim)

# locus-load against the real server fed by the real bridge.
locus_add_test(integration_locus_load_test
  SOURCES locus_load_test.cc child_process.cc
  LIBS locus_core absl::time absl::strings)
target_compile_definitions(integration_locus_load_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_LOAD_PATH="$<TARGET_FILE:locus-load>")
add_dependencies(integration_locus_load_test locus-server locus-bridge locus-load)

# A store on a full disk (a small tmpfs the test mounts and fills): the real
# locus-server process.
locus_add_test(integration_full_disk_test
  SOURCES full_disk_test.cc child_process.cc
  LIBS locus_server_test_util absl::time absl::strings)
target_compile_definitions(integration_full_disk_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(integration_full_disk_test locus-server)

# A damaged store through the real programs: locus-server refuses it,
# locus-store verifies and repairs it.
locus_add_test(integration_store_recovery_test
  SOURCES store_recovery_test.cc child_process.cc
  LIBS locus_storage absl::time absl::strings)
target_compile_definitions(integration_store_recovery_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_STORE_PATH="$<TARGET_FILE:locus-store>")
add_dependencies(integration_store_recovery_test locus-server locus-store)

# The foothold planner's 50-step walk over the simulated obstacle course:
# the real locus-server process, the simulator's frames, the planner on the
# real client library, footholds checked against the truth.
locus_add_test(integration_planner_walk_test
  SOURCES planner_walk_test.cc child_process.cc
  LIBS locus_step_planner locus_foothold_truth locus_sim absl::time absl::strings
       absl::str_format)
target_compile_definitions(integration_planner_walk_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(integration_planner_walk_test locus-server)

# locus-planner against the real server.
locus_add_test(integration_locus_planner_test
  SOURCES locus_planner_test.cc child_process.cc
  LIBS locus_step_planner locus_sim opencv_imgcodecs absl::time absl::strings absl::str_format)
target_compile_definitions(integration_locus_planner_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_PLANNER_PATH="$<TARGET_FILE:locus-planner>")
add_dependencies(integration_locus_planner_test locus-server locus-planner)
