# FrameStore back ends, record format.
locus_add_test(storage_frame_store_test
  SOURCES frame_store_test.cc
  LIBS locus_storage)
locus_add_test(storage_rocksdb_frame_store_test
  SOURCES rocksdb_frame_store_test.cc
  LIBS locus_storage RocksDB::rocksdb)
locus_add_test(storage_record_format_test
  SOURCES record_format_test.cc
  LIBS locus_storage)
