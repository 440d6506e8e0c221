# Tests of the client library (locus_client), the console (locus_console),
# the programs' flags (locus_program_flags) and the bridge's library
# (locus_bridge_lib). Client/server end-to-end tests live in
# tests/integration.
locus_add_test(client_status_conversion_test SOURCES status_conversion_test.cc
  LIBS locus_client)
locus_add_test(client_map_request_builder_test SOURCES map_request_builder_test.cc
  LIBS locus_program_flags)
locus_add_test(client_map_rendering_test SOURCES map_rendering_test.cc
  LIBS locus_console opencv_imgcodecs)
locus_add_test(client_map_rendering_annotations_test SOURCES map_rendering_annotations_test.cc
  LIBS locus_console)
locus_add_test(client_map_json_test SOURCES map_json_test.cc LIBS locus_console)
# Against a scripted in-process service (fake_terrain_map_service.h).
locus_add_test(client_terrain_map_client_test SOURCES terrain_map_client_test.cc
  LIBS locus_client)
locus_add_test(client_bridge_delivery_test SOURCES bridge_delivery_test.cc
  LIBS locus_bridge_lib)
locus_add_test(client_sim_frame_source_test SOURCES sim_frame_source_test.cc
  LIBS locus_bridge_lib)
locus_add_test(client_frame_spool_test SOURCES frame_spool_test.cc LIBS locus_bridge_lib)
# The spool in a child process killed with SIGKILL 60 times.
locus_add_test(client_frame_spool_kill_test SOURCES frame_spool_kill_test.cc
  LIBS locus_bridge_lib)
locus_add_test(client_trigger_socket_test SOURCES trigger_socket_test.cc LIBS locus_bridge_lib)
locus_add_test(client_delivery_progress_test SOURCES delivery_progress_test.cc
  LIBS locus_bridge_lib)
# Against the real server in-process (tests/server/server_test_util.h).
locus_add_test(client_elevation_map_watch_test SOURCES elevation_map_watch_test.cc
  LIBS locus_client locus_server_lib locus_server_test_util)
locus_add_test(client_map_pushback_test SOURCES map_pushback_test.cc
  LIBS locus_client locus_server_lib locus_server_test_util)
# The Python client (client/python) against the real locus-server process, with Debian's
# /usr/bin/python3 (numpy, grpcio, protobuf from deploy/install_deps.sh): its calls, and
# its TLS and token hooks against a server with TLS and a token file.
foreach(module test_python_client test_python_client_auth)
  string(REPLACE "test_" "" name ${module})
  add_test(NAME client_${name}_test
    COMMAND /usr/bin/python3 -m unittest -v ${module}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(client_${name}_test PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/client/python;LOCUS_SERVER=$<TARGET_FILE:locus-server>;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 120)
endforeach()
# locus-load's figures (the program itself runs against a real server in
# tests/integration/locus_load_test.cc).
locus_add_test(client_load_latency_recorder_test SOURCES load_latency_recorder_test.cc
  LIBS locus_load_lib)
# GeoTIFF export, read back with GDAL.
locus_add_test(client_geotiff_export_test SOURCES geotiff_export_test.cc
  LIBS locus_client_geotiff)
# The console's stats table, terminal view and subimage pictures.
locus_add_test(client_console_stats_test SOURCES console_stats_test.cc LIBS locus_console)
locus_add_test(client_terminal_map_view_test SOURCES terminal_map_view_test.cc LIBS locus_console)
locus_add_test(client_subimage_rendering_test SOURCES subimage_rendering_test.cc LIBS locus_console)
locus_add_test(client_compensation_plot_test SOURCES compensation_plot_test.cc LIBS locus_console)
# The foothold planner (client/planner).
add_subdirectory(planner)
# Scanner-to-body calibration (client/calibrate).
add_subdirectory(calibrate)
locus_add_test(client_round_robin_test SOURCES round_robin_test.cc
  LIBS locus_client)
