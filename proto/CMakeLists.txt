# Wire types (locus.v1) and the one place that converts them to core types.
# Three targets, so that a user of the messages alone does not link gRPC:
#   locus_proto_messages  the generated messages (protobuf only)
#   locus_proto_grpc      the generated service stubs (+ gRPC)
#   locus_proto           wire <-> core conversions (messages + core; no gRPC)
set(LOCUS_PROTOS
  google/rpc/status.proto
  google/rpc/error_details.proto
  locus/v1/geometry.proto
  locus/v1/frame.proto
  locus/v1/elevation_map.proto
  locus/v1/terrain_map_service.proto)
# The files that declare a service (the others give empty stubs).
set(LOCUS_SERVICE_PROTOS locus/v1/terrain_map_service.proto)

add_library(locus_proto_messages STATIC ${LOCUS_PROTOS})
target_link_libraries(locus_proto_messages PUBLIC protobuf::libprotobuf)
target_include_directories(locus_proto_messages PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
protobuf_generate(TARGET locus_proto_messages LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
# Generated code is not ours to warn about.
target_compile_options(locus_proto_messages PRIVATE -w)

add_library(locus_proto_grpc STATIC)
target_link_libraries(locus_proto_grpc PUBLIC locus_proto_messages gRPC::grpc++)
protobuf_generate(TARGET locus_proto_grpc LANGUAGE grpc
  PROTOS ${LOCUS_SERVICE_PROTOS}
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(locus_proto_grpc PRIVATE -w)

add_library(locus_proto STATIC calibration_conversions.cc compensation_conversions.cc conversions.cc
  status_details.cc)
target_link_libraries(locus_proto PUBLIC locus_proto_messages locus_core)

# The health service's messages and service (grpc/health/v1/health.proto, no
# stubs): linked into locus-server so that reflection resolves
# grpc.health.v1.Health, which gRPC's own health service has no protobuf
# descriptor for.
add_library(locus_health_proto STATIC grpc/health/v1/health.proto)
target_link_libraries(locus_health_proto PUBLIC protobuf::libprotobuf)
target_include_directories(locus_health_proto PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
protobuf_generate(TARGET locus_health_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(locus_health_proto PRIVATE -w)
