// What the PostgreSQL store adds to the FrameStore contract (which
// frame_store_test.cc checks of every back end): its schema, several stores
// over one database, the footprint's index, and an unreachable database.

#include "storage/postgres_frame_store.h"

#include <libpq-fe.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/frame_store.h"
#include "storage/internal/pg_migrations.h"
#include "tests/proto/test_frames.h"
#include "tests/storage/stored_frames.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus::storage {
namespace {

using ::locus::testing::ExpectSameFrame;
using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::Not;

class PostgresFrameStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<locus::testing::TestPostgres*> cluster = locus::testing::TestPostgres::Shared();
    ASSERT_THAT(cluster, IsOk());
    auto database = (*cluster)->NewDatabase();
    ASSERT_THAT(database, IsOk());
    database_ = *std::move(database);
  }

  std::unique_ptr<FrameStore> Open(const RetentionPolicy& retention = {}) {
    absl::StatusOr<std::unique_ptr<FrameStore>> store =
        OpenPostgresFrameStore(database_->uri(), retention);
    EXPECT_THAT(store, IsOk());
    return store.ok() ? *std::move(store) : nullptr;
  }

  // The first column of each row of `sql`, as text.
  std::vector<std::string> Query(const std::string& sql) {
    PGconn* conn = PQconnectdb(database_->uri().c_str());
    std::vector<std::string> values;
    PGresult* result = PQexec(conn, sql.c_str());
    EXPECT_EQ(PQresultStatus(result), PGRES_TUPLES_OK) << sql << ": " << PQerrorMessage(conn);
    for (int row = 0; row < PQntuples(result); ++row) values.push_back(PQgetvalue(result, row, 0));
    PQclear(result);
    PQfinish(conn);
    return values;
  }

  std::unique_ptr<locus::testing::TestPostgres::Database> database_;
};

TEST_F(PostgresFrameStoreTest, TheSchemaIsMigratedOnceAndRecorded) {
  ASSERT_NE(Open(), nullptr);
  ASSERT_NE(Open(), nullptr);
  EXPECT_THAT(Query("SELECT version || ' ' || name FROM locus_schema_migrations ORDER BY version"),
              ::testing::ElementsAre("1 frames", "2 source_state", "3 frame_totals",
                                     "4 one_totals_trigger"));
}

TEST_F(PostgresFrameStoreTest, ReplicasStartingTogetherMigrateTheSchemaOnce) {
  constexpr int kStores = 6;
  std::vector<std::thread> threads;
  std::vector<absl::Status> opened(kStores);
  for (int i = 0; i < kStores; ++i) {
    threads.emplace_back([&, i] { opened[i] = OpenPostgresFrameStore(database_->uri()).status(); });
  }
  for (std::thread& thread : threads) thread.join();
  for (const absl::Status& status : opened) EXPECT_THAT(status, IsOk());
  // Each migration of this build recorded once.
  EXPECT_THAT(Query("SELECT count(*) FROM locus_schema_migrations"),
              ::testing::ElementsAre(std::to_string(internal::PgMigrations().size())));
}

TEST_F(PostgresFrameStoreTest, ASchemaNewerThanTheProgramIsRefused) {
  ASSERT_NE(Open(), nullptr);
  Query("INSERT INTO locus_schema_migrations (version, name) VALUES (99, 'future') RETURNING 1");
  EXPECT_THAT(OpenPostgresFrameStore(database_->uri()),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("version 99")));
}

TEST_F(PostgresFrameStoreTest, TwoStoresOverOneDatabaseShareEveryFrame) {
  std::unique_ptr<FrameStore> a = Open();
  std::unique_ptr<FrameStore> b = Open();
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  const core::PreprocessedFrame frame = MakeStoredFrame("rover", 7, 1000, 24, 40, /*seed=*/1);
  ASSERT_TRUE(a->Put(frame).value().newly_stored);
  const absl::StatusOr<core::PreprocessedFrame> got = b->Get({"rover", 7});
  ASSERT_THAT(got, IsOk());
  ExpectSameFrame(*got, frame);
  ASSERT_EQ(b->List().value().size(), 1u);
  EXPECT_EQ(b->Usage().frames, 1u);
  // A bridge that re-sends to the other replica: a harmless duplicate; another
  // frame under the key: refused, whichever replica it reaches.
  EXPECT_FALSE(b->Put(frame).value().newly_stored);
  EXPECT_THAT(b->Put(MakeStoredFrame("rover", 7, 1000, 24, 40, /*seed=*/2)),
              StatusIs(absl::StatusCode::kAlreadyExists, HasSubstr("rover/7")));
}

TEST_F(PostgresFrameStoreTest, RetentionOverTwoStoresReportsEachReclaimedFrameOnce) {
  const RetentionPolicy policy{.max_frames = 10};
  std::unique_ptr<FrameStore> stores[2] = {Open(policy), Open(policy)};
  ASSERT_NE(stores[0], nullptr);
  ASSERT_NE(stores[1], nullptr);
  constexpr int kFramesPerStore = 20;
  std::vector<FrameKey> evicted[2];
  int failures[2] = {0, 0};
  std::vector<std::thread> threads;
  for (int s = 0; s < 2; ++s) {
    threads.emplace_back([&, s] {
      for (int i = 0; i < kFramesPerStore; ++i) {
        const int id = 2 * i + s;
        const absl::StatusOr<PutResult> put =
            stores[s]->Put(MakeStoredFrame("s", id, int64_t{id} * 1000, 8, 8, id));
        if (absl::IsOutOfRange(put.status())) continue;  // fell behind retention
        if (!put.ok()) {
          ++failures[s];
          continue;
        }
        evicted[s].insert(evicted[s].end(), put->evicted.begin(), put->evicted.end());
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(failures[0] + failures[1], 0);
  std::set<uint64_t> seen;
  for (const auto& keys : evicted) {
    for (const FrameKey& key : keys) {
      EXPECT_TRUE(seen.insert(key.frame_id).second) << "reported twice: " << key.frame_id;
    }
  }
  EXPECT_EQ(stores[0]->Usage().frames, 10u);
  for (const FrameInfo& info : stores[1]->List().value()) {
    EXPECT_FALSE(seen.contains(info.key.frame_id)) << "kept and reported: " << info.key.frame_id;
    EXPECT_GE(info.key.frame_id, 30u);
  }
}

// Retention reads the frame totals (locus_frame_totals, kept by triggers)
// instead of counting the table: they follow concurrent Puts with and
// without retention, duplicates and reclaims, and deletes by hand.
TEST_F(PostgresFrameStoreTest, TheFrameTotalsFollowEveryStoreAndDelete) {
  std::unique_ptr<FrameStore> unlimited = Open();
  std::unique_ptr<FrameStore> retained = Open({.max_bytes = 1 << 20, .max_frames = 15});
  ASSERT_NE(unlimited, nullptr);
  ASSERT_NE(retained, nullptr);
  std::vector<std::thread> threads;
  for (int s = 0; s < 2; ++s) {
    threads.emplace_back([&, s] {
      FrameStore& store = s == 0 ? *unlimited : *retained;
      for (int i = 0; i < 25; ++i) {
        const int id = 2 * i + s;
        const core::PreprocessedFrame frame =
            MakeStoredFrame("s", id, int64_t{id} * 1000, 8, 8, id);
        (void)store.Put(frame);
        (void)store.Put(frame);  // a duplicate stores nothing
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  const std::string counted =
      "SELECT count(*) || ' ' || coalesce(sum(record_bytes), 0) FROM locus_frames";
  const std::string totals = "SELECT frames || ' ' || record_bytes FROM locus_frame_totals";
  EXPECT_EQ(Query(totals), Query(counted));
  Query("DELETE FROM locus_frames WHERE frame_id < 45 RETURNING 1");
  EXPECT_EQ(Query(totals), Query(counted));
  EXPECT_EQ(retained->Usage().frames, unlimited->List().value().size());
}

TEST_F(PostgresFrameStoreTest, AStoreHearsWhatTheOthersStoreAndReclaimButNotItsOwn) {
  const RetentionPolicy policy{.max_frames = 2};
  std::unique_ptr<FrameStore> a = Open(policy);
  std::unique_ptr<FrameStore> b = Open(policy);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  std::mutex mu;
  std::vector<uint64_t> stored, reclaimed;
  int resyncs = 0;
  b->WatchChanges([&](const StoreChanges& changes) {
    std::lock_guard<std::mutex> lock(mu);
    for (const FrameKey& key : changes.stored) stored.push_back(key.frame_id);
    for (const FrameKey& key : changes.reclaimed) reclaimed.push_back(key.frame_id);
    resyncs += changes.resync ? 1 : 0;
  });
  const auto wait_for = [&](auto done) {
    for (int i = 0; i < 500; ++i) {
      {
        std::lock_guard<std::mutex> lock(mu);
        if (done()) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  };
  // Listening starts with a resync: what came before was unheard.
  ASSERT_TRUE(wait_for([&] { return resyncs == 1; }));
  const auto put = [](FrameStore& store, uint64_t id) {
    return store.Put(MakeStoredFrame("s", id, static_cast<int64_t>(id) * 1000, 8, 8, id)).status();
  };
  for (const uint64_t id : {1, 2, 3}) ASSERT_THAT(put(*a, id), IsOk());  // 3 reclaims 1
  ASSERT_THAT(put(*b, 10), IsOk());                                      // reclaims 2: b's own
  ASSERT_THAT(put(*a, 4), IsOk());                                       // reclaims 3
  // Notifications come in commit order: once 4 is heard, b's would have been.
  ASSERT_TRUE(wait_for([&] { return !stored.empty() && stored.back() == 4; }));
  b->WatchChanges({});
  EXPECT_THAT(stored, ::testing::ElementsAre(1, 2, 3, 4));
  EXPECT_THAT(reclaimed, ::testing::ElementsAre(1, 3));
  EXPECT_EQ(resyncs, 1);
}

TEST_F(PostgresFrameStoreTest, TheFootprintIsAGistIndexedPolygonOfTheValidPoints) {
  std::unique_ptr<FrameStore> store = Open();
  ASSERT_NE(store, nullptr);
  const core::PreprocessedFrame frame = MakeStoredFrame("rover", 1, 1000, 24, 40, /*seed=*/1);
  ASSERT_THAT(store->Put(frame), IsOk());
  const FrameInfo info = InfoOf(frame);
  ASSERT_LE(info.points_min_world_m.x(), info.points_max_world_m.x());
  const double x = (info.points_min_world_m.x() + info.points_max_world_m.x()) / 2;
  const double y = (info.points_min_world_m.y() + info.points_max_world_m.y()) / 2;
  const std::string near =
      absl::StrCat("ST_MakeEnvelope(", x, ",", y, ",", x + 0.01, ",", y + 0.01, ")");
  const std::string far = "ST_MakeEnvelope(1000, 1000, 1001, 1001)";
  const std::string query = "SELECT frame_id FROM locus_frames WHERE ST_Intersects(footprint, ";
  EXPECT_THAT(Query(query + near + ")"), ::testing::ElementsAre("1"));
  EXPECT_TRUE(Query(query + far + ")").empty());
  // The planner takes the GiST index for the query when it must choose.
  const std::vector<std::string> plan =
      Query("SET enable_seqscan = off; EXPLAIN " + query + near + ")");
  bool uses_index = false;
  for (const std::string& line : plan)
    uses_index |= line.find("locus_frames_footprint") != std::string::npos;
  EXPECT_TRUE(uses_index) << ::testing::PrintToString(plan);
}

TEST_F(PostgresFrameStoreTest, RecordsAreStoredCompressed) {
  std::unique_ptr<FrameStore> store = Open();
  ASSERT_NE(store, nullptr);
  // A whole scanner frame of smooth ranges, as terrain gives.
  core::RangeFrame raw = locus::testing::MakeTestFrame("rover", 1, 1000, 256, 256, /*seed=*/1);
  for (std::size_t i = 0; i < raw.range_counts.size(); ++i) {
    raw.range_counts[i] = static_cast<uint16_t>(1500 + i / 256);
    raw.reflectance[i] = 800;
  }
  const absl::StatusOr<core::PreprocessedFrame> frame = core::PreprocessFrame(raw);
  ASSERT_THAT(frame, IsOk());
  ASSERT_THAT(store->Put(*frame), IsOk());
  const std::vector<std::string> sizes =
      Query("SELECT pg_column_size(record)::text || ' ' || record_bytes::text FROM locus_frames");
  ASSERT_EQ(sizes.size(), 1u);
  long stored = 0, uncompressed = 0;
  ASSERT_EQ(std::sscanf(sizes[0].c_str(), "%ld %ld", &stored, &uncompressed), 2);
  std::printf("a 256 x 256 frame's record: %ld bytes stored, %ld uncompressed\n", stored,
              uncompressed);
  EXPECT_LT(stored, uncompressed) << sizes[0];
}

TEST_F(PostgresFrameStoreTest, AnUnreachableDatabaseIsUnavailableNamedWithoutItsPassword) {
  const absl::StatusOr<std::unique_ptr<FrameStore>> store =
      OpenFrameStore("postgres:postgresql://locus:secret-word@/nodb?host=/nonexistent-locus-dir");
  EXPECT_THAT(store, StatusIs(absl::StatusCode::kUnavailable, HasSubstr("/nodb")));
  EXPECT_THAT(store.status().message(), Not(HasSubstr("secret-word")));
}

}  // namespace
}  // namespace locus::storage
