# FrameStore back ends: in-memory (tests) and embedded RocksDB (the default).
# Core and RocksDB only: the store has its own record format, no proto.
add_library(locus_storage STATIC
  source_state_store.cc
  frame_info.cc
  frame_store.cc
  memory_frame_store.cc
  retention_policy.cc
  rocksdb_source_state_store.cc
  rocksdb_frame_store.cc
  store_salvage.cc
  internal/byte_reading.cc
  internal/open_recovery.cc
  internal/record_format.cc
  internal/rocksdb_database.cc
  internal/same_frame.cc
  internal/store_contents.cc
  internal/table_scan.cc
  internal/wal_scan.cc)
target_include_directories(locus_storage PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locus_storage
  PUBLIC locus_core absl::status absl::statusor
  PRIVATE RocksDB::rocksdb absl::strings absl::time Threads::Threads)

# locus-store verify|repair DIR: checks and salvages a RocksDB store.
add_executable(locus-store locus_store_main.cc)
target_link_libraries(locus-store PRIVATE locus_storage locus_program)
