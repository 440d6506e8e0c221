# The project's programs as child processes (ChildProcess, ServerProcess),
# for these tests and the benches.
add_library(locus_child_process STATIC child_process.cc server_process.cc)
target_link_libraries(locus_child_process PUBLIC absl::status absl::statusor absl::time absl::strings)
target_include_directories(locus_child_process PUBLIC ${PROJECT_SOURCE_DIR})

locus_add_test(integration_end_to_end_test
  SOURCES end_to_end_test.cc
  LIBS locus_child_process locus_client locus_client_geotiff locus_sim locus_core
       opencv_imgcodecs)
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
  SOURCES locus_load_test.cc
  LIBS locus_child_process locus_core)
target_compile_definitions(integration_locus_load_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_LOAD_PATH="$<TARGET_FILE:locus-load>")
add_dependencies(integration_locus_load_test locus-server locus-bridge locus-load)

# A store on a full disk (a small tmpfs the test mounts and fills): the real
# locus-server process.
locus_add_test(integration_full_disk_test
  SOURCES full_disk_test.cc
  LIBS locus_child_process locus_server_test_util)
target_compile_definitions(integration_full_disk_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(integration_full_disk_test locus-server)

# A damaged store through the real programs: locus-server refuses a damaged
# log and maps around a corrupt record; locus-store verifies and repairs.
locus_add_test(integration_store_recovery_test
  SOURCES store_recovery_test.cc
  LIBS locus_child_process locus_storage locus_client)
target_compile_definitions(integration_store_recovery_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_STORE_PATH="$<TARGET_FILE:locus-store>")
add_dependencies(integration_store_recovery_test locus-server locus-bridge locus-store)

# kill -9 of the real locus-server during ingest by the real locus-bridge, six
# times at seeded random points; locus-store verify after each.
locus_add_test(integration_kill_nine_during_ingest_test
  SOURCES kill_nine_during_ingest_test.cc
  LIBS locus_child_process locus_client)
target_compile_definitions(integration_kill_nine_during_ingest_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_STORE_PATH="$<TARGET_FILE:locus-store>")
add_dependencies(integration_kill_nine_during_ingest_test locus-server locus-bridge locus-store)

# A store whose writes fail (the running server's file-size limit lowered,
# then lifted; no mount or privilege needed): the real server, bridge and
# locus-store.
locus_add_test(integration_store_write_failure_test
  SOURCES store_write_failure_test.cc
  LIBS locus_child_process locus_server_test_util)
target_compile_definitions(integration_store_write_failure_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_STORE_PATH="$<TARGET_FILE:locus-store>")
add_dependencies(integration_store_write_failure_test locus-server locus-bridge locus-store)

# The foothold planner's 50-step walk over the simulated obstacle course:
# the real locus-server process, the simulator's frames, the planner on the
# real client library, footholds checked against the truth.
locus_add_test(integration_planner_walk_test
  SOURCES planner_walk_test.cc
  LIBS locus_child_process locus_step_planner locus_foothold_truth locus_sim absl::time absl::strings
       absl::str_format)
target_compile_definitions(integration_planner_walk_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(integration_planner_walk_test locus-server)

# locus-planner against the real server.
locus_add_test(integration_locus_planner_test
  SOURCES locus_planner_test.cc
  LIBS locus_child_process locus_step_planner locus_sim opencv_imgcodecs absl::time absl::strings absl::str_format)
target_compile_definitions(integration_locus_planner_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_PLANNER_PATH="$<TARGET_FILE:locus-planner>")
add_dependencies(integration_locus_planner_test locus-server locus-planner)

# A 75 s soak (tests/bench/soak.cc): maps at a fixed rate while the bridge
# ingests at four times the scanner's rate; no unintended error, bounded RSS.
locus_add_test(integration_soak_test
  SOURCES soak_test.cc
  LIBS locus_child_process)
target_compile_definitions(integration_soak_test PRIVATE LOCUS_SOAK_PATH="$<TARGET_FILE:locus_soak>")
add_dependencies(integration_soak_test locus_soak)

# Who may do what through the real programs: TLS, tokens, SIGHUP.
locus_add_test(integration_auth_programs_test
  SOURCES auth_programs_test.cc
  LIBS locus_child_process locus_auth_test_support)
target_compile_definitions(integration_auth_programs_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_CONSOLE_PATH="$<TARGET_FILE:locus-console>"
  LOCUS_LOAD_PATH="$<TARGET_FILE:locus-load>")
add_dependencies(integration_auth_programs_test locus-server locus-bridge locus-console locus-load)

# A flood of refused calls against the real server: the log keeps to its
# rate limit and counts every refusal.
locus_add_test(integration_refused_call_log_test
  SOURCES refused_call_log_test.cc
  LIBS locus_child_process locus_auth_test_support)
target_compile_definitions(integration_refused_call_log_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(integration_refused_call_log_test locus-server)

# Keepalive on a watch: the real locus-server process, the real client.
locus_add_test(integration_watch_keepalive_test
  SOURCES watch_keepalive_test.cc
  LIBS locus_child_process locus_client locus_server_test_util absl::time)
target_compile_definitions(integration_watch_keepalive_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(integration_watch_keepalive_test locus-server)

# The bridge's sources through the real programs (bridge_sources_fixture.h):
# record and replay, the scanner driver against locus-scanner-emulator, PNG
# directory import, dem: scenarios.
locus_add_test(integration_bridge_sources_test
  SOURCES bridge_sources_fixture.cc bridge_replay_test.cc bridge_device_test.cc
          bridge_dem_scenario_test.cc bridge_png_import_test.cc
  LIBS locus_child_process locus_bridge_lib locus_client locus_storage locus_device locus_sim
       locus_sim_dem locus_core)
# The dem: test reads ../shared/data's Hinwil DEM when that folder exists (a
# generated GeoTIFF otherwise).
set(LOCUS_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")
cmake_path(NORMAL_PATH LOCUS_SHARED_DATA_DIR)
if(EXISTS "${LOCUS_SHARED_DATA_DIR}/dem/swiss_hinwil_2m.tif")
  target_compile_definitions(integration_bridge_sources_test PRIVATE
    LOCUS_SHARED_DATA_DIR="${LOCUS_SHARED_DATA_DIR}")
endif()
target_compile_definitions(integration_bridge_sources_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_EMULATOR_PATH="$<TARGET_FILE:locus-scanner-emulator>")
add_dependencies(integration_bridge_sources_test locus-server locus-bridge locus-scanner-emulator)

# Any robot: frames with no legs and with four legs (each with its geometry)
# stored and mapped by the real locus-server process.
locus_add_test(integration_any_robot_test
  SOURCES any_robot_test.cc
  LIBS locus_child_process locus_client locus_sim locus_core)
target_compile_definitions(integration_any_robot_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(integration_any_robot_test locus-server)

# Delivery that loses nothing: the real locus-bridge with an on-disk spool
# and the real locus-server, either killed with kill -9; SIGTERM and a
# restart; a full spool; the walking system's trigger socket.
locus_add_test(integration_bridge_spool_test
  SOURCES bridge_spool_test.cc
  LIBS locus_child_process locus_bridge_lib)
target_compile_definitions(integration_bridge_spool_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_STORE_PATH="$<TARGET_FILE:locus-store>")
add_dependencies(integration_bridge_spool_test locus-server locus-bridge locus-store)

# The bridge tags new frames with the server's calibration for its source:
# the real locus-calibrate --apply, locus-bridge and locus-server, the store
# read back.
locus_add_test(integration_bridge_calibration_test
  SOURCES bridge_calibration_test.cc
  LIBS locus_child_process locus_client locus_storage locus_sim locus_proto locus_core)
target_compile_definitions(integration_bridge_calibration_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_CALIBRATE_PATH="$<TARGET_FILE:locus-calibrate>")
add_dependencies(integration_bridge_calibration_test locus-server locus-bridge locus-calibrate)

# The bridge's progress display on a pseudo-terminal (forkpty, libutil): the
# real locus-bridge and locus-server.
locus_add_test(integration_bridge_terminal_test
  SOURCES bridge_terminal_test.cc
  LIBS locus_child_process util absl::strings)
target_compile_definitions(integration_bridge_terminal_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>")
add_dependencies(integration_bridge_terminal_test locus-server locus-bridge)

# Every program's command line: --help, --version, --flagfile.
locus_add_test(integration_programs_command_line_test
  SOURCES programs_command_line_test.cc
  LIBS locus_child_process)
target_compile_definitions(integration_programs_command_line_test PRIVATE
  LOCUS_PROJECT_VERSION="${PROJECT_VERSION}"
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_CONSOLE_PATH="$<TARGET_FILE:locus-console>"
  LOCUS_LOAD_PATH="$<TARGET_FILE:locus-load>"
  LOCUS_PLANNER_PATH="$<TARGET_FILE:locus-planner>"
  LOCUS_STORE_PATH="$<TARGET_FILE:locus-store>"
  LOCUS_LTM_EVAL_PATH="$<TARGET_FILE:locus_ltm_eval>"
  LOCUS_EMULATOR_PATH="$<TARGET_FILE:locus-scanner-emulator>"
  LOCUS_CALIBRATE_PATH="$<TARGET_FILE:locus-calibrate>")
add_dependencies(integration_programs_command_line_test
  locus-server locus-bridge locus-console locus-load locus-planner locus-store locus_ltm_eval
  locus-scanner-emulator locus-calibrate)

# The bridge's and the client programs' log with --log_format=json: stderr
# only JSON lines, stdout their data as before.
locus_add_test(integration_programs_json_log_test
  SOURCES programs_json_log_test.cc
  LIBS locus_child_process protobuf::libprotobuf)
target_compile_definitions(integration_programs_json_log_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_CONSOLE_PATH="$<TARGET_FILE:locus-console>"
  LOCUS_LOAD_PATH="$<TARGET_FILE:locus-load>"
  LOCUS_PLANNER_PATH="$<TARGET_FILE:locus-planner>"
  LOCUS_STORE_PATH="$<TARGET_FILE:locus-store>")
add_dependencies(integration_programs_json_log_test
  locus-server locus-bridge locus-console locus-load locus-planner locus-store)

# A real locus-server's log (--log_format=json: request ids, no token) and
# /metrics (checked by promtool when it is installed).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
locus_add_test(integration_observability_test
  SOURCES observability_test.cc
  LIBS locus_child_process locus_server_test_util locus_auth_test_support PkgConfig::CPP_HTTPLIB)
target_compile_definitions(integration_observability_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
add_dependencies(integration_observability_test locus-server)

# Closed-loop elevation compensation and calibration through the real
# programs: the controller and the calibration locus-calibrate applied
# survive kill -9 (RocksDB store); the paper's Figure 8 over a 371-step
# simulated walk, plotted by the real locus-console.
locus_add_test(integration_compensation_restart_test
  SOURCES compensation_restart_test.cc
  LIBS locus_child_process locus_client locus_sim locus_proto)
target_compile_definitions(integration_compensation_restart_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_CALIBRATE_PATH="$<TARGET_FILE:locus-calibrate>")
add_dependencies(integration_compensation_restart_test locus-server locus-calibrate)
locus_add_test(integration_figure8_compensation_test
  SOURCES figure8_compensation_test.cc
  LIBS locus_child_process locus_client locus_sim locus_proto opencv_imgcodecs)
target_compile_definitions(integration_figure8_compensation_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_CONSOLE_PATH="$<TARGET_FILE:locus-console>")
add_dependencies(integration_figure8_compensation_test locus-server locus-console)

# Two real locus-server replicas over one PostgreSQL + PostGIS database (a
# real cluster, the `postgres` fixture), the real bridge and client.
if(LOCUS_POSTGRES)
  locus_add_test(integration_postgres_replicas_test
    SOURCES postgres_replicas_test.cc
    LIBS locus_child_process locus_client
    POSTGRES)
  target_compile_definitions(integration_postgres_replicas_test PRIVATE
    LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
    LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>")
  add_dependencies(integration_postgres_replicas_test locus-server locus-bridge)

  # kill -9 of the replica taking the real bridge's frames (round robin over
  # two), and the database stopped and started again under load (a cluster
  # of the test's own): nothing acked is lost.
  foreach(test postgres_failover postgres_restart postgres_partition)
    locus_add_test(integration_${test}_test
      SOURCES ${test}_test.cc
      LIBS locus_child_process locus_client locus_storage locus_server_test_util
      POSTGRES)
    target_compile_definitions(integration_${test}_test PRIVATE
      LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
      LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>")
    add_dependencies(integration_${test}_test locus-server locus-bridge)
  endforeach()

  # The correction and the calibration set through one replica are the
  # other's at once, and after the database restarted while it was cut off.
  locus_add_test(integration_postgres_source_state_test
    SOURCES postgres_source_state_test.cc
    LIBS locus_child_process locus_client locus_sim locus_proto
    POSTGRES)
  target_compile_definitions(integration_postgres_source_state_test PRIVATE
    LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>")
  add_dependencies(integration_postgres_source_state_test locus-server)
endif()

# locus-store export|import: the bridge's walk in a RocksDB store, moved into
# a PostgreSQL database (the `postgres` fixture) and back; servers on each.
if(LOCUS_POSTGRES)
  locus_add_test(integration_store_export_test
    SOURCES store_export_test.cc
    LIBS locus_child_process locus_client
    POSTGRES)
  target_compile_definitions(integration_store_export_test PRIVATE
    LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
    LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
    LOCUS_STORE_PATH="$<TARGET_FILE:locus-store>")
  add_dependencies(integration_store_export_test locus-server locus-bridge locus-store)
endif()
