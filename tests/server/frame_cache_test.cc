#include "server/frame_cache.h"

#include <memory>

#include "core/plane_pool.h"
#include "core/preprocessed_frame.h"
#include "gtest/gtest.h"
#include "tests/server/test_frames.h"
#include "tests/storage/stored_frames.h"

namespace locus::server {
namespace {

// A frame of rows x cols whose images are allocated (what the cache counts).
std::shared_ptr<const core::PreprocessedFrame> FrameOf(uint64_t id, int rows = 16, int cols = 16) {
  auto frame = std::make_shared<core::PreprocessedFrame>();
  frame->frame.frame_id = id;
  frame->range_m = cv::Mat1f::zeros(rows, cols);
  frame->quad_ok = cv::Mat1b::zeros(rows - 1, cols - 1);
  frame->edges = cv::Mat1b::zeros(rows, cols);
  frame->invalid_reason = cv::Mat1b::zeros(rows, cols);
  frame->frame.range_counts.assign(rows * cols, 0);
  frame->frame.reflectance.assign(rows * cols, 0);
  return frame;
}

storage::FrameKey Key(uint64_t id) { return {"s", id}; }

TEST(FrameCacheTest, DecodedBytesCountImagesSamplesAndPyramid) {
  const std::size_t bytes = DecodedFrameBytes(*FrameOf(1, 256, 256));
  // 256 x 256: 4 (metres) + 1 + 1 + 2 + 2 bytes a pixel, plus quads and pyramid.
  EXPECT_GT(bytes, 256u * 256u * 10u);
  EXPECT_LT(bytes, 256u * 256u * 18u);
}

TEST(FrameCacheTest, ABudgetPlannedFromTheScannerIsWhatTheCachedFormOfItsFrameHolds) {
  testing::PlaneFrameOptions options;
  options.rows = 48;
  options.cols = 80;
  absl::StatusOr<core::PreprocessedFrame> frame =
      core::PreprocessFrame(testing::MakePlaneFrame(options));
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_EQ(DecodedFrameBytes(frame->frame.scanner), DecodedFrameBytes(CachedFormOf(*frame)));
  EXPECT_LT(DecodedFrameBytes(CachedFormOf(*frame)), DecodedFrameBytes(*frame));
}

TEST(FrameCacheTest, TheCachedFormKeepsWhatMapsReadInPooledBuffersAndDropsTheRest) {
  absl::StatusOr<core::PreprocessedFrame> frame =
      core::PreprocessFrame(testing::MakePlaneFrame(testing::PlaneFrameOptions{}));
  ASSERT_TRUE(frame.ok()) << frame.status();
  const core::PreprocessedFrame cached = CachedFormOf(*frame);
  const core::PlanePool& pool = core::PlanePool::Shared();
  EXPECT_TRUE(pool.Holds(cached.range_m));
  EXPECT_TRUE(pool.Holds(cached.quad_ok));
  EXPECT_TRUE(pool.Holds(cached.edges));
  EXPECT_TRUE(locus::testing::SameBits(cached.range_m, frame->range_m));
  EXPECT_TRUE(locus::testing::SameBits(cached.quad_ok, frame->quad_ok));
  EXPECT_TRUE(locus::testing::SameBits(cached.edges, frame->edges));
  // The pyramid, rebuilt over the copies, answers as the original does.
  for (int r = 0; r + 8 < frame->quad_ok.rows; r += 7) {
    for (int c = 0; c + 8 < frame->quad_ok.cols; c += 5) {
      EXPECT_EQ(cached.range_pyramid.MinInterpolableRange(r, c, r + 8, c + 8),
                frame->range_pyramid.MinInterpolableRange(r, c, r + 8, c + 8));
    }
  }
  EXPECT_EQ(cached.frame.range_counts.capacity(), 0u);  // freed, not only emptied
  EXPECT_EQ(cached.frame.reflectance.capacity(), 0u);
  EXPECT_TRUE(cached.invalid_reason.empty());
  EXPECT_EQ(cached.valid_pixels, frame->valid_pixels);
  EXPECT_EQ(cached.frame.acquired_ns, frame->frame.acquired_ns);
  // A frame whose planes are the pool's already is not copied again.
  const core::PreprocessedFrame again = CachedFormOf(cached);
  EXPECT_EQ(again.range_m.data, cached.range_m.data);
  EXPECT_EQ(again.edges.data, cached.edges.data);
}

TEST(FrameCacheTest, EvictsTheLeastRecentlyUsedToStayWithinBudget) {
  const std::size_t frame_bytes = DecodedFrameBytes(*FrameOf(1));
  FrameCache cache(3 * frame_bytes);
  for (uint64_t id = 1; id <= 3; ++id) cache.Insert(Key(id), FrameOf(id));
  EXPECT_EQ(cache.size(), 3u);
  ASSERT_NE(cache.Find(Key(1)), nullptr);  // 1 is now the most recently used
  cache.Insert(Key(4), FrameOf(4));        // evicts 2, the least recently used
  EXPECT_EQ(cache.Find(Key(2)), nullptr);
  EXPECT_NE(cache.Find(Key(1)), nullptr);
  EXPECT_NE(cache.Find(Key(3)), nullptr);
  EXPECT_NE(cache.Find(Key(4)), nullptr);
  EXPECT_EQ(cache.bytes(), 3 * frame_bytes);
  EXPECT_LE(cache.bytes(), cache.budget_bytes());
}

TEST(FrameCacheTest, AFrameLargerThanTheBudgetIsNotCached) {
  FrameCache cache(DecodedFrameBytes(*FrameOf(1)));
  cache.Insert(Key(1), FrameOf(1));
  cache.Insert(Key(2), FrameOf(2, 64, 64));
  EXPECT_EQ(cache.Find(Key(2)), nullptr);
  EXPECT_NE(cache.Find(Key(1)), nullptr);  // not evicted for nothing
  FrameCache none(0);
  none.Insert(Key(1), FrameOf(1));
  EXPECT_EQ(none.size(), 0u);
}

TEST(FrameCacheTest, EraseAndReplaceKeepTheByteCountRight) {
  FrameCache cache(std::size_t{1} << 20);
  cache.Insert(Key(1), FrameOf(1));
  cache.Insert(Key(1), FrameOf(1, 32, 32));
  EXPECT_EQ(cache.size(), 1u);
  EXPECT_EQ(cache.bytes(), DecodedFrameBytes(*FrameOf(1, 32, 32)));
  cache.Erase(Key(1));
  cache.Erase(Key(7));
  EXPECT_EQ(cache.size(), 0u);
  EXPECT_EQ(cache.bytes(), 0u);
}

TEST(FrameCacheTest, AnEvictedFrameLivesOnWhileShared) {
  FrameCache cache(DecodedFrameBytes(*FrameOf(1)));
  cache.Insert(Key(1), FrameOf(1));
  const std::shared_ptr<const core::PreprocessedFrame> in_use = cache.Find(Key(1));
  cache.Insert(Key(2), FrameOf(2));
  EXPECT_EQ(cache.Find(Key(1)), nullptr);
  EXPECT_EQ(in_use->frame.frame_id, 1u);
  EXPECT_EQ(in_use->range_m.rows, 16);
}

}  // namespace
}  // namespace locus::server
