// A database an older Locus migrated to 0003 (two trigger functions keeping
// locus_frame_totals) is upgraded to this build's schema (0004: one function
// on TG_OP) when a store opens it, and the totals stay exact through the
// inserts and deletes before and after.

#include <libpq-fe.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/internal/pg_migrations.h"
#include "storage/postgres_frame_store.h"
#include "tests/storage/stored_frames.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus::storage {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::testing::ElementsAre;

class PostgresMigrations : public ::testing::Test {
 protected:
  void SetUp() override {
    auto database = locus::testing::TestPostgres::NewSharedDatabase();
    ASSERT_THAT(database, IsOk());
    database_ = *std::move(database);
    conn_ = PQconnectdb(database_->uri().c_str());
    ASSERT_EQ(PQstatus(conn_), CONNECTION_OK) << PQerrorMessage(conn_);
  }
  void TearDown() override { PQfinish(conn_); }

  // Runs `sql` (statements); false, with the error reported, when it fails.
  bool Run(const std::string& sql) {
    PGresult* result = PQexec(conn_, sql.c_str());
    const ExecStatusType status = PQresultStatus(result);
    const bool ok = status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK;
    EXPECT_TRUE(ok) << sql << ": " << PQerrorMessage(conn_);
    PQclear(result);
    return ok;
  }
  // The first column of each row of `sql`, as text.
  std::vector<std::string> Query(const std::string& sql) {
    PGresult* result = PQexec(conn_, sql.c_str());
    EXPECT_EQ(PQresultStatus(result), PGRES_TUPLES_OK) << sql << ": " << PQerrorMessage(conn_);
    std::vector<std::string> values;
    for (int row = 0; row < PQntuples(result); ++row) values.push_back(PQgetvalue(result, row, 0));
    PQclear(result);
    return values;
  }
  // "FRAMES BYTES" as the totals say and as the table counts.
  std::string Totals() {
    return Query("SELECT frames || ' ' || record_bytes FROM locus_frame_totals").at(0);
  }
  std::string Counted() {
    return Query("SELECT count(*) || ' ' || coalesce(sum(record_bytes), 0) FROM locus_frames")
        .at(0);
  }

  // The schema as a Locus that knew migrations up to `version` left it
  // (pg_migrations.cc's table and records).
  void MigrateTo(int version) {
    ASSERT_TRUE(
        Run("CREATE TABLE locus_schema_migrations (version integer PRIMARY KEY, name text NOT "
            "NULL, applied_at timestamptz NOT NULL DEFAULT now())"));
    for (const internal::PgMigration& migration : internal::PgMigrations()) {
      if (migration.version > version) break;
      ASSERT_TRUE(
          Run(absl::StrCat("BEGIN; ", std::string(migration.sql),
                           "; INSERT INTO locus_schema_migrations (version, name) VALUES (",
                           migration.version, ", '", std::string(migration.name), "'); COMMIT")));
    }
  }

  // A row of the frames' table written as under 0003 (the store's format
  // does not matter to the totals, only record_bytes).
  bool InsertRow(uint64_t frame_id, int64_t record_bytes) {
    return Run(absl::StrCat("INSERT INTO locus_frames VALUES ('old', ", frame_id, ", ", frame_id,
                            ", 0, '{1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1}', NULL, ", record_bytes,
                            ", '\\x00', '\\x00')"));
  }

  std::unique_ptr<locus::testing::TestPostgres::Database> database_;
  PGconn* conn_ = nullptr;
};

TEST_F(PostgresMigrations, ADatabaseAt0003IsUpgradedAndItsTotalsStayExact) {
  MigrateTo(3);
  if (HasFatalFailure()) return;
  ASSERT_THAT(Query("SELECT proname FROM pg_proc WHERE proname LIKE 'locus_count%' ORDER BY 1"),
              ElementsAre("locus_count_deleted_frames", "locus_count_stored_frames"));
  for (uint64_t id = 1; id <= 5; ++id) ASSERT_TRUE(InsertRow(id, 100 * id));
  ASSERT_TRUE(Run("DELETE FROM locus_frames WHERE frame_id = 2"));
  ASSERT_EQ(Totals(), "4 1300");

  // Opening upgrades it: one function, both triggers on it.
  absl::StatusOr<std::unique_ptr<FrameStore>> store =
      OpenPostgresFrameStore(database_->uri(), {.max_frames = 6});
  ASSERT_THAT(store, IsOk());
  EXPECT_THAT(Query("SELECT version || ' ' || name FROM locus_schema_migrations ORDER BY 1"),
              ElementsAre("1 frames", "2 source_state", "3 frame_totals", "4 one_totals_trigger"));
  EXPECT_THAT(Query("SELECT proname FROM pg_proc WHERE proname LIKE 'locus_count%'"),
              ElementsAre("locus_count_frames"));
  EXPECT_THAT(Query("SELECT DISTINCT p.proname FROM pg_trigger t JOIN pg_proc p ON p.oid = "
                    "t.tgfoid WHERE t.tgrelid = 'locus_frames'::regclass"),
              ElementsAre("locus_count_frames"));
  EXPECT_EQ(Totals(), "4 1300");

  // Deletes and inserts of every kind keep them: by hand, one statement of
  // several rows, and the store's Puts and retention (6 frames kept).
  ASSERT_TRUE(Run("DELETE FROM locus_frames WHERE frame_id IN (1, 3)"));
  EXPECT_EQ(Totals(), Counted());
  EXPECT_EQ(Totals(), "2 900");
  for (uint64_t id = 10; id < 20; ++id) {
    ASSERT_THAT(
        (*store)->Put(MakeStoredFrame("new", id, static_cast<int64_t>(id) * 1000, 8, 8, id)),
        IsOk());
    ASSERT_EQ(Totals(), Counted()) << "after frame " << id;
  }
  EXPECT_EQ(Query("SELECT frames FROM locus_frame_totals").at(0), "6");
  ASSERT_TRUE(Run("DELETE FROM locus_frames"));
  EXPECT_EQ(Totals(), "0 0");
}

TEST_F(PostgresMigrations, TheTotalsFunctionRefusesAnUpdateTrigger) {
  absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenPostgresFrameStore(database_->uri());
  ASSERT_THAT(store, IsOk());
  // Fired on anything but INSERT or DELETE it would count nothing silently;
  // it says so instead.
  ASSERT_TRUE(
      Run("CREATE TRIGGER misused AFTER UPDATE ON locus_frames REFERENCING NEW TABLE AS "
          "changed_rows FOR EACH STATEMENT EXECUTE FUNCTION locus_count_frames()"));
  ASSERT_THAT((*store)->Put(MakeStoredFrame("s", 1, 1000, 8, 8, 1)), IsOk());
  PGresult* result = PQexec(conn_, "UPDATE locus_frames SET received_ns = received_ns");
  EXPECT_EQ(PQresultStatus(result), PGRES_FATAL_ERROR);
  EXPECT_THAT(PQerrorMessage(conn_), ::testing::HasSubstr("fired on UPDATE"));
  PQclear(result);
}

}  // namespace
}  // namespace locus::storage
