# Wire types (locus.v1) and the one place that converts them to core types.
set(LOCUS_PROTOS
  google/rpc/status.proto
  google/rpc/error_details.proto
  locus/v1/geometry.proto
  locus/v1/frame.proto
  locus/v1/elevation_map.proto
  locus/v1/terrain_map_service.proto)

add_library(locus_proto_gen STATIC ${LOCUS_PROTOS})
target_link_libraries(locus_proto_gen PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(locus_proto_gen PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET locus_proto_gen LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET locus_proto_gen LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
# Generated code is not ours to warn about.
target_compile_options(locus_proto_gen PRIVATE -w)

add_library(locus_proto STATIC conversions.cc status_details.cc)
target_link_libraries(locus_proto PUBLIC locus_proto_gen locus_core)
