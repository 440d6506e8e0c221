// `locus-store export|import` between a rover's RocksDB store and the
// PostgreSQL database, with the real programs: the bridge's simulated walk
// into a server on RocksDB, the store exported to a fresh database and
// imported back into a new RocksDB store, and a server on each answering the
// same map bit for bit. The database is a real cluster
// (tests/support/test_postgres.h).

#include <libpq-fe.h>

#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/postgres_database_test.h"
#include "tests/integration/server_process.h"
#include "tests/integration/walk_maps.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::RunProgram;
using ::testing::HasSubstr;

constexpr int kSteps = 6;

class StoreExport : public testing::PostgresDatabaseTest {
 protected:
  // The walk, streamed by the bridge into a server on `store_spec`, stopped.
  void Walk(const std::string& store_spec) {
    auto server = testing::ServerProcess::Start(LOCUS_SERVER_PATH, store_spec, dir_, log_);
    ASSERT_THAT(server, IsOk());
    auto code = RunProgram(
        LOCUS_BRIDGE_PATH,
        {"--server", server->address(), "--source", "sim", "--scenario", "obstacle-course",
         "--steps", std::to_string(kSteps), "--noise-m", "0.02", "--seed", "5"},
        log_, absl::Seconds(120));
    ASSERT_THAT(code, IsOk());
    ASSERT_EQ(*code, 0);
    ASSERT_THAT(server->Stop(), IsOk());
  }

  // The map a server on `store_spec` answers (the server stopped after).
  absl::StatusOr<client::ElevationMapReply> MapFrom(const std::string& store_spec) {
    auto server = testing::ServerProcess::Start(LOCUS_SERVER_PATH, store_spec, dir_, log_);
    if (!server.ok()) return server.status();
    auto map = testing::RequestMap(server->address(), testing::GroundAheadOfTheWalk());
    (void)server->Stop();
    return map;
  }

  // Runs locus-store; its exit code, its output in *output.
  int Store(const std::vector<std::string>& args, std::string* output) {
    static int run = 0;
    const std::string log = dir_ + "/locus-store-" + std::to_string(run++) + ".log";
    auto code = RunProgram(LOCUS_STORE_PATH, args, log, absl::Seconds(120));
    *output = testing::ReadFile(log);
    EXPECT_THAT(code, IsOk());
    return code.ok() ? *code : -1;
  }

  void Sql(const std::string& sql) {
    PGconn* conn = PQconnectdb(database_->uri().c_str());
    PGresult* result = PQexec(conn, sql.c_str());
    EXPECT_EQ(PQresultStatus(result), PGRES_COMMAND_OK) << sql << ": " << PQerrorMessage(conn);
    PQclear(result);
    PQfinish(conn);
  }

  std::string rover() const { return dir_ + "/rover"; }
};

TEST_F(StoreExport, ExportedAndImportedBackTheServersAnswerTheSameMapBitForBit) {
  ASSERT_NO_FATAL_FAILURE(Walk("rocksdb:" + rover()));
  auto on_rover = MapFrom("rocksdb:" + rover());
  ASSERT_THAT(on_rover, IsOk());
  EXPECT_EQ(on_rover->map.stats.images_examined, kSteps);
  EXPECT_GT(on_rover->map.stats.cells_known, 0);

  std::string output;
  ASSERT_EQ(Store({"export", rover(), database_->uri()}, &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("6 frames: 6 copied, 0 already present, 0 failed"));
  EXPECT_THAT(output, HasSubstr("progress"));
  auto on_database = MapFrom("postgres:" + database_->uri());
  ASSERT_THAT(on_database, IsOk());
  EXPECT_TRUE(testing::SameMapBitForBit(on_rover->map, on_database->map));

  const std::string back = dir_ + "/back";
  ASSERT_EQ(Store({"import", database_->uri(), back}, &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("6 frames: 6 copied, 0 already present, 0 failed"));
  auto on_back = MapFrom("rocksdb:" + back);
  ASSERT_THAT(on_back, IsOk());
  EXPECT_TRUE(testing::SameMapBitForBit(on_rover->map, on_back->map));
  // What it holds verifies as a store the server wrote.
  ASSERT_EQ(Store({"verify", back}, &output), 0) << output;
}

TEST_F(StoreExport, ASecondExportCopiesNothingNew) {
  ASSERT_NO_FATAL_FAILURE(Walk("rocksdb:" + rover()));
  std::string output;
  ASSERT_EQ(Store({"export", rover(), "postgres:" + database_->uri()}, &output), 0) << output;
  ASSERT_EQ(Store({"export", rover(), database_->uri()}, &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("6 frames: 0 copied, 6 already present, 0 failed"));
}

TEST_F(StoreExport, AFlippedByteInOneRecordIsReportedTheRestCopiedAndTheExitCodeIsOne) {
  ASSERT_NO_FATAL_FAILURE(Walk("rocksdb:" + rover()));
  std::string output;
  ASSERT_EQ(Store({"export", rover(), database_->uri()}, &output), 0) << output;
  Sql("UPDATE locus_frames SET record = set_byte(record, 100000, get_byte(record, 100000) # 1)"
      " WHERE frame_id = 3");
  ASSERT_EQ(Store({"import", database_->uri(), dir_ + "/back"}, &output), 1) << output;
  EXPECT_THAT(output, HasSubstr("6 frames: 5 copied, 0 already present, 1 failed"));
  EXPECT_THAT(output, HasSubstr("failed sim-obstacle-course-s5/3: DATA_LOSS"));
  EXPECT_THAT(output, HasSubstr("frame_not_copied"));
  ASSERT_EQ(Store({"verify", dir_ + "/back"}, &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("5 ok, 0 corrupt"));
}

}  // namespace
}  // namespace locus
