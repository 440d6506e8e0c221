#ifndef LOCUS_STORAGE_POSTGRES_FRAME_STORE_H_
#define LOCUS_STORAGE_POSTGRES_FRAME_STORE_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "storage/frame_store.h"
#include "storage/retention_policy.h"

namespace locus::storage {

// Opens the frame store in a PostgreSQL 15 + PostGIS database, `conninfo`
// a libpq URI or key=value string ("postgresql://user@host:5432/locus").
// Any number of stores (server replicas) may share one database. Opening
// brings the schema up to date (storage/postgres_migrations/, applied under
// an advisory lock) and reclaims what lies outside `retention`. Each Put is
// one transaction, answered after COMMIT; retention runs in it under an
// advisory lock, so one store at a time reclaims, and each reclaimed frame is
// reported by exactly one Put. Records are the RocksDB store's
// (storage/internal/record_format.h), compressed by the database.
// UNAVAILABLE naming the database (without its password) when it cannot be
// reached; FAILED_PRECONDITION for a schema newer than this build;
// INTERNAL for other database errors. `clock` stamps receive times (empty:
// absl::Now()).
absl::StatusOr<std::unique_ptr<FrameStore>> OpenPostgresFrameStore(
    const std::string& conninfo, const RetentionPolicy& retention = {}, ReceiveClock clock = {});

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_POSTGRES_FRAME_STORE_H_
