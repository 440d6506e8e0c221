// The spatial index over frames' ground footprints: a query finds exactly
// the frames whose footprint meets the region (checked against a linear
// scan on random footprints and regions), newest first, by source; frames
// removed (evicted) are no longer found.

#include "server/footprint_index.h"

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/ground_footprint.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace locus::server {
namespace {

using ::testing::ElementsAre;

std::shared_ptr<const FrameGeometry> Frame(std::string source_id, uint64_t frame_id,
                                           int64_t acquired_ns,
                                           const std::vector<Eigen::Vector2d>& points) {
  auto frame = std::make_shared<FrameGeometry>();
  frame->key = {std::move(source_id), frame_id};
  frame->acquired_ns = acquired_ns;
  frame->footprint = core::FootprintOfPoints(points);
  return frame;
}

core::Polygon2 Square(double x0, double y0, double size) {
  return core::Polygon2{{{x0, y0}, {x0 + size, y0}, {x0 + size, y0 + size}, {x0, y0 + size}}};
}

std::vector<uint64_t> Ids(const std::vector<std::shared_ptr<const FrameGeometry>>& frames) {
  std::vector<uint64_t> ids;
  for (const auto& frame : frames) ids.push_back(frame->key.frame_id);
  return ids;
}

TEST(FootprintIndex, FindsTheFramesOverTheRegionNewestFirst) {
  FootprintIndex index(2.0);
  // Footprints along x: frame i covers [4i, 4i + 6] x [-3, 3].
  for (int i = 0; i < 6; ++i) {
    index.Insert(Frame("a", i + 1, /*acquired_ns=*/100 - i,
                       {{4.0 * i, -3}, {4.0 * i + 6, -3}, {4.0 * i + 6, 3}, {4.0 * i, 3}}));
  }
  // x in [9, 10]: frames 2 (4..10) and 3 (8..14); frame 2 is newer.
  EXPECT_THAT(Ids(index.FramesOver(Square(9.0, 0.0, 1.0), "")), ElementsAre(2, 3));
  EXPECT_THAT(Ids(index.FramesOver(Square(100.0, 0.0, 1.0), "")), ElementsAre());
  EXPECT_THAT(Ids(index.FramesOver(Square(-50.0, -50.0, 100.0), "")),
              ElementsAre(1, 2, 3, 4, 5, 6));
  EXPECT_EQ(index.size(), 6u);
}

TEST(FootprintIndex, FiltersBySourceAndOrdersTiesByFrameId) {
  FootprintIndex index;
  const std::vector<Eigen::Vector2d> square{{0, 0}, {5, 0}, {5, 5}, {0, 5}};
  index.Insert(Frame("a", 1, 10, square));
  index.Insert(Frame("b", 2, 10, square));
  index.Insert(Frame("a", 3, 5, square));
  EXPECT_THAT(Ids(index.FramesOver(Square(1, 1, 1), "")), ElementsAre(2, 1, 3));
  EXPECT_THAT(Ids(index.FramesOver(Square(1, 1, 1), "a")), ElementsAre(1, 3));
  EXPECT_THAT(Ids(index.FramesOver(Square(1, 1, 1), "c")), ElementsAre());
}

TEST(FootprintIndex, RemovedAndReplacedFramesAreGoneFromEveryBucket) {
  FootprintIndex index(1.0);
  index.Insert(Frame("a", 1, 1, {{0, 0}, {10, 0}, {10, 10}, {0, 10}}));
  index.Insert(Frame("a", 2, 2, {{0, 0}, {3, 0}, {3, 3}, {0, 3}}));
  EXPECT_TRUE(index.Remove({"a", 1}));
  EXPECT_FALSE(index.Remove({"a", 1}));
  EXPECT_THAT(Ids(index.FramesOver(Square(8, 8, 1), "")), ElementsAre());
  EXPECT_THAT(Ids(index.FramesOver(Square(1, 1, 1), "")), ElementsAre(2));
  // Same key again, elsewhere: only the new footprint counts.
  index.Insert(Frame("a", 2, 2, {{20, 20}, {23, 20}, {23, 23}, {20, 23}}));
  EXPECT_THAT(Ids(index.FramesOver(Square(1, 1, 1), "")), ElementsAre());
  EXPECT_THAT(Ids(index.FramesOver(Square(21, 21, 1), "")), ElementsAre(2));
  EXPECT_EQ(index.size(), 1u);
}

TEST(FootprintIndex, HugeFootprintsAndQueriesAreFoundWithoutTheGrid) {
  FootprintIndex index(1.0);
  // 10 km across: more buckets than the grid takes for one frame.
  index.Insert(Frame("a", 1, 1, {{-5000, -5000}, {5000, -5000}, {5000, 5000}, {-5000, 5000}}));
  index.Insert(Frame("a", 2, 2, {{0, 0}, {1, 0}, {1, 1}, {0, 1}}));
  EXPECT_THAT(Ids(index.FramesOver(Square(3000, 3000, 1), "")), ElementsAre(1));
  EXPECT_THAT(Ids(index.FramesOver(Square(0.2, 0.2, 0.5), "")), ElementsAre(2, 1));
  EXPECT_THAT(Ids(index.FramesOver(Square(-1e6, -1e6, 2e6), "")), ElementsAre(2, 1));
  EXPECT_TRUE(index.Remove({"a", 1}));
  EXPECT_THAT(Ids(index.FramesOver(Square(3000, 3000, 1), "")), ElementsAre());
}

TEST(FootprintIndex, AgreesWithALinearScanOnRandomFootprints) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FootprintIndex index(2.0);
  std::vector<std::shared_ptr<const FrameGeometry>> all;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector2d centre(100.0 * unit(rng), 100.0 * unit(rng));
    std::vector<Eigen::Vector2d> points;
    for (int k = 0; k < 5; ++k) {
      points.push_back(centre + Eigen::Vector2d(12.0 * unit(rng) - 6.0, 12.0 * unit(rng) - 6.0));
    }
    all.push_back(Frame(i % 2 ? "a" : "b", i + 1, static_cast<int64_t>(1000 * unit(rng)), points));
    index.Insert(all.back());
  }
  for (int q = 0; q < 200; ++q) {
    const core::Polygon2 region =
        Square(110.0 * unit(rng) - 5.0, 110.0 * unit(rng) - 5.0, 0.2 + 5.0 * unit(rng));
    std::vector<uint64_t> expected;
    std::vector<std::shared_ptr<const FrameGeometry>> hits;
    for (const auto& frame : all) {
      if (frame->key.source_id == "a" && core::FootprintMeetsPolygon(frame->footprint, region)) {
        hits.push_back(frame);
      }
    }
    std::sort(hits.begin(), hits.end(), [](const auto& x, const auto& y) {
      return x->acquired_ns != y->acquired_ns ? x->acquired_ns > y->acquired_ns
                                              : x->key.frame_id > y->key.frame_id;
    });
    EXPECT_EQ(Ids(index.FramesOver(region, "a")), Ids(hits)) << "query " << q;
  }
}

}  // namespace
}  // namespace locus::server
