# locus-server: the gRPC layer around the core (Image Queue Manager, Local
# Terrain Mapper), the frame store, health and reflection.
locus_find_package(OpenSSL)  # SHA-256 of tokens, PEM checks

add_library(locus_server_lib STATIC
  calibration_service.cc
  compensation_service.cc
  auth/auth_interceptor.cc
  auth/call_authorizer.cc
  auth/listen_security.cc
  auth/tls_identity.cc
  auth/method_policy.cc
  auth/token_table.cc
  footprint_index.cc
  frame_cache.cc
  frame_listeners.cc
  handlers/configure_compensation.cc
  handlers/get_calibration.cc
  handlers/get_compensation.cc
  handlers/get_elevation_map.cc
  handlers/get_stats.cc
  handlers/get_subimages.cc
  handlers/report_foot_contacts.cc
  handlers/set_calibration.cc
  handlers/stream_frames.cc
  handlers/watch_elevation_map.cc
  image_queue.cc
  image_queue_changes.cc
  internal/call_cancellation.cc
  internal/frame_stream_reactor.cc
  internal/map_job.cc
  internal/map_open_region.cc
  internal/map_reply_limit.cc
  internal/map_watch_reactor.cc
  internal/raw_messages.cc
  internal/task_timer.cc
  internal/subimage_stream_reactor.cc
  internal/work_tracker.cc
  locus_server.cc
  map_admission.cc
  observability/call_observer.cc
  observability/metrics_http_server.cc
  observability/prometheus_text.cc
  observability/rpc_metrics.cc
  observability/server_metrics.cc
  preprocess_config.cc
  service_stats.cc
  source_state_sync.cc
  status_conversion.cc
  store_health.cc
  subimage_query.cc
  subimage_selector.cc
  terrain_map_service.cc
  worker_pool.cc)
target_include_directories(locus_server_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locus_server_lib PUBLIC
  locus_proto locus_proto_grpc locus_storage locus_core
  gRPC::grpc++ gRPC::grpc++_reflection
  absl::status absl::statusor absl::strings absl::synchronization absl::time
  absl::flat_hash_map absl::flat_hash_set
  OpenSSL::Crypto Threads::Threads)
# Logging (program/logging.h); the health descriptor for reflection; the
# /metrics HTTP server (Debian's cpp-httplib, through pkg-config).
# By name, not as an imported target, so that the installed package
# (cmake/LocusInstall.cmake) needs no pkg-config of its own to link it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED cpp-httplib)
target_compile_options(locus_server_lib PRIVATE ${CPP_HTTPLIB_CFLAGS_OTHER})
target_link_libraries(locus_server_lib PUBLIC locus_program
                                       PRIVATE locus_health_proto ${CPP_HTTPLIB_LIBRARIES})

add_executable(locus-server main.cc)
target_link_libraries(locus-server PRIVATE
  locus_server_lib locus_program locus_program_grpc absl::flags absl::strings)
