# FrameStore back ends: in-memory (tests), embedded RocksDB (the default) and,
# with LOCUS_POSTGRES, PostgreSQL + PostGIS (libpq). Core, RocksDB, libpq and
# program/'s log only: the store has its own record format, no proto.
add_library(locus_storage STATIC
  source_state_store.cc
  frame_info.cc
  frame_store.cc
  memory_frame_store.cc
  retention_policy.cc
  rocksdb_source_state_store.cc
  rocksdb_frame_store.cc
  store_salvage.cc
  store_spec.cc
  store_transfer.cc
  internal/byte_reading.cc
  internal/open_recovery.cc
  internal/record_format.cc
  internal/rocksdb_database.cc
  internal/rocksdb_store_recovery.cc
  internal/same_frame.cc
  internal/store_contents.cc
  internal/table_scan.cc
  internal/wal_scan.cc
  internal/write_probe.cc)
target_include_directories(locus_storage PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locus_storage
  PUBLIC locus_core absl::status absl::statusor
  PRIVATE RocksDB::rocksdb absl::strings absl::time Threads::Threads
          locus_program)  # RocksDB's own log lines are program::Log events

if(LOCUS_POSTGRES)
  # The schema's migrations, NNNN_name.sql, built in as string literals.
  file(GLOB migrations CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/postgres_migrations/*.sql)
  list(SORT migrations)
  set(LOCUS_PG_MIGRATION_ENTRIES "")
  set(last_version 0)
  foreach(migration IN LISTS migrations)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${migration})
    get_filename_component(stem ${migration} NAME_WE)
    if(NOT stem MATCHES "^([0-9][0-9][0-9][0-9])_([a-z0-9_]+)$")
      message(FATAL_ERROR "${migration}: a migration is named NNNN_name.sql")
    endif()
    set(name ${CMAKE_MATCH_2})
    string(REGEX REPLACE "^0+" "" version ${CMAKE_MATCH_1})
    math(EXPR expected "${last_version} + 1")
    if(NOT version EQUAL expected)
      message(FATAL_ERROR "${migration}: expected migration ${expected} next")
    endif()
    set(last_version ${version})
    file(READ ${migration} sql)
    string(APPEND LOCUS_PG_MIGRATION_ENTRIES
           "      {${version}, \"${name}\", R\"locus_sql(${sql})locus_sql\"},\n")
  endforeach()
  configure_file(internal/pg_migrations_list.cc.in
                 ${CMAKE_CURRENT_BINARY_DIR}/pg_migrations_list.cc @ONLY)
  target_sources(locus_storage PRIVATE
    postgres_frame_store.cc
    postgres_source_state_store.cc
    internal/pg_change_feed.cc
    internal/pg_connection.cc
    internal/pg_migrations.cc
    ${CMAKE_CURRENT_BINARY_DIR}/pg_migrations_list.cc)
  target_compile_definitions(locus_storage PRIVATE LOCUS_HAVE_POSTGRES=1)
  target_link_libraries(locus_storage PRIVATE PostgreSQL::PostgreSQL absl::str_format)
endif()

# locus-store verify|repair DIR: checks and salvages a RocksDB store;
# locus-store export|import: moves its frames into PostgreSQL and back.
add_executable(locus-store locus_store_main.cc)
target_link_libraries(locus-store PRIVATE locus_storage locus_program absl::strings absl::time)
