# FrameStore back ends, record format.
locus_add_test(storage_frame_store_test
  SOURCES frame_store_test.cc
  LIBS locus_storage
  POSTGRES POSTGRES_TESTS "/postgres( |$)")
locus_add_test(storage_rocksdb_frame_store_test
  SOURCES rocksdb_frame_store_test.cc
  LIBS locus_storage RocksDB::rocksdb)
locus_add_test(storage_rocksdb_frame_read_cost_test
  SOURCES rocksdb_frame_read_cost_test.cc
  LIBS locus_storage RocksDB::rocksdb)
locus_add_test(storage_record_format_test
  SOURCES record_format_test.cc
  LIBS locus_storage)
# Damaged store files: what opening does, what verify and repair find.
add_executable(storage_frame_writer frame_writer_main.cc)
target_link_libraries(storage_frame_writer PRIVATE locus_storage locus_test_support)
locus_add_test(storage_rocksdb_recovery_test
  SOURCES rocksdb_recovery_test.cc
  LIBS locus_storage)
target_compile_definitions(storage_rocksdb_recovery_test PRIVATE
  LOCUS_FRAME_WRITER_PATH="$<TARGET_FILE:storage_frame_writer>")
add_dependencies(storage_rocksdb_recovery_test storage_frame_writer)
locus_add_test(storage_store_salvage_test
  SOURCES store_salvage_test.cc
  LIBS locus_storage)
locus_add_test(storage_source_state_store_test
  SOURCES source_state_store_test.cc
  LIBS locus_storage
  POSTGRES POSTGRES_TESTS "(/postgres( |$)|^PostgresSourceStateStore[.])")
if(LOCUS_POSTGRES)
  locus_add_test(storage_postgres_frame_store_test
    SOURCES postgres_frame_store_test.cc
    LIBS locus_storage
    POSTGRES)
  # FrameStore::ListOver on the footprint's GiST index, against RocksDB's.
  locus_add_test(storage_postgres_region_query_test
    SOURCES postgres_region_query_test.cc
    LIBS locus_storage
    POSTGRES)
  # A database at migration 0003 upgraded to this build's schema.
  locus_add_test(storage_postgres_migrations_test
    SOURCES postgres_migrations_test.cc
    LIBS locus_storage
    POSTGRES)
  # locus-store export|import: a RocksDB store into the database and back.
  locus_add_test(storage_store_transfer_test
    SOURCES store_transfer_test.cc
    LIBS locus_storage
    POSTGRES)
endif()
# Its own binary: it replaces the global operator new to measure allocations.
locus_add_test(storage_record_format_lying_header_test
  SOURCES record_format_lying_header_test.cc
  LIBS locus_storage)
locus_add_test(storage_rocksdb_write_failure_test
  SOURCES rocksdb_write_failure_test.cc
  LIBS locus_storage locus_program protobuf::libprotobuf)
