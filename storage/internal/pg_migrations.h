#ifndef LOCUS_STORAGE_INTERNAL_PG_MIGRATIONS_H_
#define LOCUS_STORAGE_INTERNAL_PG_MIGRATIONS_H_

// The schema of the PostgreSQL stores: versioned SQL files
// (storage/postgres_migrations/NNNN_name.sql, built into the library), each
// applied once, in order, and recorded in the table locus_schema_migrations.

#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "storage/internal/pg_connection.h"

namespace locus::storage::internal {

struct PgMigration {
  int version = 0;
  std::string_view name;
  std::string_view sql;
};

// Every migration of this build, by version (generated from the .sql files).
const std::vector<PgMigration>& PgMigrations();

// The advisory lock keys (pg_advisory_lock(key1, key2)) the stores share
// between replicas: "LOCU" and what the lock guards.
inline constexpr int kPgLockClass = 0x4C4F4355;
inline constexpr int kPgMigrationLock = 1;
inline constexpr int kPgFrameWriteLock = 2;

// Brings the database's schema up to this build's: under a session
// advisory lock (replicas starting together wait for one another), applies
// each migration not yet recorded, each in its own transaction with its
// record. FAILED_PRECONDITION naming the versions when the database holds a
// migration newer than this build knows (a newer Locus wrote it); the
// connection's errors otherwise (UNAVAILABLE, INTERNAL for a failed
// migration, naming it).
absl::Status ApplyPgMigrations(PgConnection& conn);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_PG_MIGRATIONS_H_
