// FrameStore::ListOver, the subimage query's candidates: the PostgreSQL
// store's ST_Intersects on the footprint's GiST index answers what the
// RocksDB store's filter of List answers, for the same frames. A real
// cluster (tests/support/test_postgres.h).

#include <libpq-fe.h>

#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/frame_store.h"
#include "tests/storage/stored_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus::storage {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr int kFrames = 24;

std::vector<uint64_t> Ids(const std::vector<FrameInfo>& infos) {
  std::vector<uint64_t> ids;
  for (const FrameInfo& info : infos) ids.push_back(info.key.frame_id);
  return ids;
}

// A small triangle at (x, y).
core::Polygon2 TriangleAt(double x, double y, double size = 0.05) {
  return core::Polygon2{{{x, y}, {x + size, y}, {x, y + size}}};
}

class PostgresRegionQueryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto database = locus::testing::TestPostgres::NewSharedDatabase();
    ASSERT_THAT(database, IsOk());
    database_ = *std::move(database);
    auto postgres = OpenFrameStore("postgres:" + database_->uri());
    auto rocksdb = OpenFrameStore("rocksdb:" + dir_.path() + "/store");
    ASSERT_THAT(postgres, IsOk());
    ASSERT_THAT(rocksdb, IsOk());
    postgres_ = *std::move(postgres);
    rocksdb_ = *std::move(rocksdb);
    for (int id = 0; id < kFrames; ++id) {
      const core::PreprocessedFrame frame =
          MakeStoredFrame("s", id, 1000 * (id + 1), 24, 40, static_cast<uint32_t>(100 + id));
      ASSERT_THAT(postgres_->Put(frame), IsOk());
      ASSERT_THAT(rocksdb_->Put(frame), IsOk());
    }
  }

  // Both stores' answers, equal (frames and order); the ids.
  std::vector<uint64_t> Over(const core::Polygon2& region) {
    auto from_postgres = postgres_->ListOver(region);
    auto from_rocksdb = rocksdb_->ListOver(region);
    EXPECT_THAT(from_postgres, IsOk());
    EXPECT_THAT(from_rocksdb, IsOk());
    if (!from_postgres.ok() || !from_rocksdb.ok()) return {};
    EXPECT_EQ(Ids(*from_postgres), Ids(*from_rocksdb));
    return Ids(*from_postgres);
  }

  std::string Plan(const std::string& sql) {
    PGconn* conn = PQconnectdb(database_->uri().c_str());
    PQclear(PQexec(conn, "SET enable_seqscan = off"));
    PGresult* result = PQexec(conn, ("EXPLAIN " + sql).c_str());
    std::string plan;
    for (int row = 0; row < PQntuples(result); ++row) plan += PQgetvalue(result, row, 0);
    PQclear(result);
    PQfinish(conn);
    return plan;
  }

  locus::testing::TempDir dir_;
  std::unique_ptr<locus::testing::TestPostgres::Database> database_;
  std::unique_ptr<FrameStore> postgres_;
  std::unique_ptr<FrameStore> rocksdb_;
};

TEST_F(PostgresRegionQueryTest, TheDatabaseFindsTheFramesOverARegionAsTheRocksDbStoreDoes) {
  auto infos = rocksdb_->List();
  ASSERT_THAT(infos, IsOk());
  int partial = 0;
  for (const FrameInfo& info : *infos) {
    // Just inside each frame's box, at its far corner: that frame and
    // those whose boxes reach that far.
    const Eigen::Vector3d& min = info.points_min_world_m;
    const Eigen::Vector3d& max = info.points_max_world_m;
    const std::vector<uint64_t> ids = Over(TriangleAt(max.x() - 0.06, max.y() - 0.06));
    EXPECT_THAT(ids, ::testing::Contains(info.key.frame_id));
    if (ids.size() < kFrames) ++partial;
    // Just beyond it: not that frame.
    EXPECT_THAT(Over(TriangleAt(max.x() + 0.001, min.y() - 0.5, 0.2)),
                ::testing::Not(::testing::Contains(info.key.frame_id)));
  }
  EXPECT_GT(partial, 0) << "every region met every frame: the test tells nothing";
  EXPECT_THAT(Over(TriangleAt(500.0, 500.0)), IsEmpty());
  // A concave region around everything.
  EXPECT_EQ(
      Over(core::Polygon2{{{-100, -100}, {100, -100}, {0, 0}, {100, 100}, {-100, 100}}}).size(),
      static_cast<std::size_t>(kFrames));
}

TEST_F(PostgresRegionQueryTest, TheQueryUsesTheFootprintsGistIndex) {
  EXPECT_THAT(Plan("SELECT info FROM locus_frames WHERE ST_Intersects(footprint,"
                   " ST_GeomFromText('POLYGON((0 0,1 0,0 1,0 0))'))"),
              HasSubstr("locus_frames_footprint"));
}

}  // namespace
}  // namespace locus::storage
