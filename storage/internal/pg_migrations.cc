#include "storage/internal/pg_migrations.h"

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"

namespace locus::storage::internal {
namespace {

absl::Status ApplyLocked(PgConnection& conn) {
  LOCUS_RETURN_IF_ERROR(
      conn.ExecScript("CREATE TABLE IF NOT EXISTS locus_schema_migrations ("
                      " version integer PRIMARY KEY, name text NOT NULL,"
                      " applied_at timestamptz NOT NULL DEFAULT now())",
                      "creating locus_schema_migrations"));
  LOCUS_ASSIGN_OR_RETURN(PgResult applied,
                         conn.Exec("SELECT coalesce(max(version), 0) FROM locus_schema_migrations",
                                   {}, "reading locus_schema_migrations"));
  LOCUS_ASSIGN_OR_RETURN(const int64_t current, applied.Int(0, 0));
  const std::vector<PgMigration>& migrations = PgMigrations();
  const int latest = migrations.empty() ? 0 : migrations.back().version;
  if (current > latest) {
    return absl::FailedPreconditionError(absl::StrCat(
        conn.name(), ": the database's schema is at version ", current, ", newer than the ", latest,
        " this program knows: run a locus-server at least as new as the one that wrote it"));
  }
  for (const PgMigration& migration : migrations) {
    if (migration.version <= current) continue;
    const std::string what =
        absl::StrCat("schema migration ", migration.version, " (", AsAbsl(migration.name), ")");
    LOCUS_RETURN_IF_ERROR(InTransaction(conn, [&]() -> absl::Status {
      LOCUS_RETURN_IF_ERROR(conn.ExecScript(migration.sql, what));
      return conn
          .Exec("INSERT INTO locus_schema_migrations (version, name) VALUES ($1, $2)",
                {PgInt(migration.version), PgText(std::string(migration.name))}, what)
          .status();
    }));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ApplyPgMigrations(PgConnection& conn) {
  const std::vector<PgParam> lock = {PgInt(kPgLockClass), PgInt(kPgMigrationLock)};
  LOCUS_RETURN_IF_ERROR(
      conn.Exec("SELECT pg_advisory_lock($1::int, $2::int)", lock, "locking the schema").status());
  absl::Status applied = ApplyLocked(conn);
  // Unlocked whatever happened (a lost connection unlocks by itself).
  (void)conn.Exec("SELECT pg_advisory_unlock($1::int, $2::int)", lock, "unlocking the schema");
  return applied;
}

}  // namespace locus::storage::internal
