# FrameStore back ends: in-memory (tests) and embedded RocksDB (the default).
add_library(locus_storage STATIC
  frame_info.cc
  frame_store.cc
  memory_frame_store.cc
  retention_policy.cc
  rocksdb_frame_store.cc
  internal/record_format.cc
  internal/same_frame.cc)
target_include_directories(locus_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locus_storage
  PUBLIC locus_core locus_proto absl::status absl::statusor
  PRIVATE RocksDB::rocksdb absl::strings Threads::Threads)
