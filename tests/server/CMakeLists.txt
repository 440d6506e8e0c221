# Tests of locus-server: units (pool, image queue, status conversion), the
# real server in-process through the generated stub, and the program itself.

# A client-side copy of the reflection messages (a test package: see the
# .proto file). The health messages are proto/'s (locus_health_proto).
add_library(locus_server_test_protos STATIC
  locus_test/reflection.proto)
target_link_libraries(locus_server_test_protos PUBLIC protobuf::libprotobuf)
target_include_directories(locus_server_test_protos PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET locus_server_test_protos LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(locus_server_test_protos PRIVATE -w)

add_library(locus_server_test_util STATIC server_test_util.cc test_frames.cc rover_fleet.cc)
target_include_directories(locus_server_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locus_server_test_util PUBLIC
  locus_server_test_protos locus_health_proto locus_proto locus_proto_grpc locus_core gRPC::grpc++
  absl::status absl::statusor absl::synchronization Threads::Threads)

locus_add_test(server_worker_pool_test
  SOURCES worker_pool_test.cc
  LIBS locus_server_lib)
locus_add_test(server_work_tracker_test
  SOURCES work_tracker_test.cc
  LIBS locus_server_lib)
locus_add_test(server_status_conversion_test
  SOURCES status_conversion_test.cc
  LIBS locus_server_lib)
locus_add_test(server_service_stats_test
  SOURCES service_stats_test.cc
  LIBS locus_server_lib)
locus_add_test(server_image_queue_test
  SOURCES image_queue_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_image_queue_damaged_record_test
  SOURCES image_queue_damaged_record_test.cc
  LIBS locus_server_lib locus_server_test_util RocksDB::rocksdb)
locus_add_test(server_frame_listeners_test
  SOURCES frame_listeners_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_frame_cache_test
  SOURCES frame_cache_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_locus_server_storage_test
  SOURCES locus_server_storage_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_preprocess_config_test
  SOURCES preprocess_config_test.cc
  LIBS locus_server_lib)
locus_add_test(server_task_timer_test
  SOURCES task_timer_test.cc
  LIBS locus_server_lib)
locus_add_test(server_map_would_use_frame_test
  SOURCES map_would_use_frame_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_map_watch_test
  SOURCES map_watch_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_footprint_index_test
  SOURCES footprint_index_test.cc
  LIBS locus_server_lib)
locus_add_test(server_image_queue_subimage_test
  SOURCES image_queue_subimage_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_subimage_service_test
  SOURCES subimage_service_test.cc
  LIBS locus_server_lib locus_server_test_util locus_client)
locus_add_test(server_terrain_map_service_test
  SOURCES terrain_map_service_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_same_key_stream_order_test
  SOURCES same_key_stream_order_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_ingest_under_map_load_test
  SOURCES ingest_under_map_load_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_map_admission_test
  SOURCES map_admission_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_map_request_limits_test
  SOURCES map_request_limits_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_undecodable_messages_test
  SOURCES undecodable_messages_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_main_test
  SOURCES locus_server_main_test.cc
  LIBS locus_server_test_util)
target_compile_definitions(server_main_test PRIVATE
  LOCUS_SERVER_BINARY="$<TARGET_FILE:locus-server>")
add_dependencies(server_main_test locus-server)

locus_add_test(server_simulated_walk_test
  SOURCES simulated_walk_test.cc
  LIBS locus_server_lib locus_server_test_util locus_sim)

locus_add_test(server_store_health_test
  SOURCES store_health_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_field_violation_details_test
  SOURCES field_violation_details_test.cc
  LIBS locus_server_lib locus_server_test_util locus_client)
locus_add_test(server_map_budget_test
  SOURCES map_budget_test.cc
  LIBS locus_server_lib locus_server_test_util)
locus_add_test(server_map_pass_over_test
  SOURCES map_pass_over_test.cc
  LIBS locus_server_lib locus_sim)

# Who may do what: token files, roles, sources, TLS (certificates made by
# openssl at test time).
add_library(locus_auth_test_support STATIC auth_test_support.cc)
target_link_libraries(locus_auth_test_support PUBLIC locus_server_lib locus_client GTest::gtest
                                                     absl::strings
                                                     absl::str_format)
locus_add_test(server_auth_token_file_test
  SOURCES auth_token_file_test.cc
  LIBS locus_server_lib)
locus_add_test(server_auth_roles_test
  SOURCES auth_roles_test.cc
  LIBS locus_server_lib locus_server_test_util locus_auth_test_support locus_client)
locus_add_test(server_auth_ingest_sources_test
  SOURCES auth_ingest_sources_test.cc
  LIBS locus_server_lib locus_server_test_util locus_auth_test_support locus_client)
locus_add_test(server_tls_listener_test
  SOURCES tls_listener_test.cc
  LIBS locus_server_lib locus_auth_test_support locus_client)

# Reflection resolves every service (health included) for a generic client;
# health says NOT_SERVING while a shutdown drains.
locus_add_test(server_reflection_and_health_test
  SOURCES reflection_and_health_test.cc
  LIBS locus_server_lib locus_server_test_util)

# GetStats: version, uptime, the cache and the queues.
locus_add_test(server_stats_test
  SOURCES server_stats_test.cc
  LIBS locus_server_lib locus_server_test_util)

locus_add_test(server_compensation_service_test
  SOURCES compensation_service_test.cc
  LIBS locus_server_lib locus_server_test_util locus_client)
locus_add_test(server_calibration_service_test
  SOURCES calibration_service_test.cc
  LIBS locus_server_lib locus_server_test_util locus_client)
# Image Queue Managers of two replicas over one PostgreSQL database (the
# `postgres` fixture).
if(LOCUS_POSTGRES)
  locus_add_test(server_image_queue_replicas_test
    SOURCES image_queue_replicas_test.cc
    LIBS locus_server_lib locus_server_test_util
    POSTGRES)
endif()
# What one replica changes of a source's state, re-read by another.
locus_add_test(server_calibration_registry_test
  SOURCES calibration_registry_test.cc
  LIBS locus_server_lib)
locus_add_test(server_source_state_sync_test
  SOURCES source_state_sync_test.cc
  LIBS locus_server_lib)
