// ImageQueue's subimage query (SelectSubimages, LoadSubimages): on plane frames taken along
// a line, the frames whose view holds a region's prism, newest first, each
// with core::SubimageRect's rectangle; capped, filtered by source; the
// same answer for the same prism in another region frame; the default band
// spans the frames over the region; frames reloaded from the store are
// indexed too.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/subimage.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/image_queue.h"
#include "storage/frame_store.h"
#include "tests/server/image_queue_reads.h"
#include "tests/server/test_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::testing::ElementsAre;
using testing::FramesSeeing;
using testing::MakePlaneFrame;
using testing::PlaneFrameOptions;

// Frames 1..5 with the body at x = 0, 5, 10, 15, 20 (1 m above the ground
// plane z = 0, heading +x: each sees the ground from about 1.1 m to 9 m
// ahead); frame 1 is the newest.
core::RangeFrame FrameAt(int id, const std::string& source_id = "test-scanner") {
  PlaneFrameOptions options;
  options.source_id = source_id;
  options.frame_id = id;
  options.acquired_ns = 1'000'000'000LL * (10 - id);
  options.body_position_m = Eigen::Vector3d(5.0 * (id - 1), 0.0, 1.0);
  return MakePlaneFrame(options);
}

class ImageQueueSubimageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto queue = ImageQueue::Create(storage::OpenFrameStore("memory").value());
    ASSERT_THAT(queue, IsOk());
    queue_ = *std::move(queue);
    for (int id = 1; id <= 5; ++id) ASSERT_THAT(queue_->Ingest(FrameAt(id)), IsOk());
  }

  // x in [11.5, 12.5], y in [-0.5, 0.5]: seen by the bodies at x = 5 and 10.
  static core::Polygon2 Region() {
    return core::Polygon2{{{11.5, -0.5}, {12.5, -0.5}, {12.5, 0.5}, {11.5, 0.5}}};
  }

  static std::vector<uint64_t> Ids(const std::vector<FrameSubimage>& subimages) {
    std::vector<uint64_t> ids;
    for (const FrameSubimage& s : subimages) ids.push_back(s.frame->frame.frame_id);
    return ids;
  }

  std::unique_ptr<ImageQueue> queue_;
};

TEST_F(ImageQueueSubimageTest, FramesThatSeeTheRegionNewestFirstWithTheirRectangles) {
  const core::ElevationBand band{-0.3, 0.3};
  const std::vector<FrameSubimage> seen = FramesSeeing(*queue_, Region(), band, "", 0);
  ASSERT_THAT(Ids(seen), ElementsAre(2, 3));
  for (const FrameSubimage& subimage : seen) {
    const core::RangeFrame& frame = subimage.frame->frame;
    EXPECT_EQ(subimage.geometry->key.frame_id, frame.frame_id);
    const core::PixelRect expected =
        core::SubimageRect(frame.scanner, frame.sensor_in_world, core::RegionPrism{Region(), band});
    EXPECT_EQ(subimage.rect, expected);
    EXPECT_FALSE(subimage.rect.empty());
    EXPECT_LT(subimage.rect.pixel_count(), frame.scanner.rows * frame.scanner.cols / 4)
        << "a 1 m^2 patch is a small part of the image";
  }
}

TEST_F(ImageQueueSubimageTest, CapsTheCountAndFiltersBySource) {
  const core::ElevationBand band{-0.3, 0.3};
  EXPECT_THAT(Ids(FramesSeeing(*queue_, Region(), band, "", 1)), ElementsAre(2));
  EXPECT_THAT(Ids(FramesSeeing(*queue_, Region(), band, "test-scanner", 0)), ElementsAre(2, 3));
  EXPECT_THAT(Ids(FramesSeeing(*queue_, Region(), band, "another", 0)), ElementsAre());
  ASSERT_THAT(queue_->Ingest(FrameAt(3, "another")), IsOk());
  EXPECT_THAT(Ids(FramesSeeing(*queue_, Region(), band, "another", 0)), ElementsAre(3));
  EXPECT_EQ(FramesSeeing(*queue_, Region(), band, "", 0).size(), 3u);
}

TEST_F(ImageQueueSubimageTest, NothingSeesARegionOutOfEveryView) {
  const core::Polygon2 beside{{{11.5, 20.0}, {12.5, 20.0}, {12.5, 21.0}, {11.5, 21.0}}};
  EXPECT_THAT(Ids(FramesSeeing(*queue_, beside, {-0.3, 0.3}, "", 0)), ElementsAre());
  // Over the region, but far above what any frame looks at.
  EXPECT_THAT(Ids(FramesSeeing(*queue_, Region(), {30.0, 31.0}, "", 0)), ElementsAre());
}

TEST_F(ImageQueueSubimageTest, TheSamePrismInAnotherRegionFrameGivesTheSameAnswer) {
  const core::ElevationBand band{-0.3, 0.3};
  const std::vector<FrameSubimage> world = FramesSeeing(*queue_, Region(), band, "", 0);
  SubimageQuery query;
  // A frame turned 90 degrees about z, 1 m up, at the region's centre.
  query.region_in_world =
      core::PoseFromTranslationRpy(Eigen::Vector3d(12.0, 0.0, 1.0), 0.0, 0.0, M_PI / 2);
  query.polygon = core::Polygon2{{{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}};
  query.band = core::ElevationBand{-1.3, -0.7};
  const SubimageSelection turned = FramesSeeing(*queue_, query);
  ASSERT_EQ(Ids(turned.frames), Ids(world));
  for (std::size_t i = 0; i < world.size(); ++i) {
    EXPECT_EQ(turned.frames[i].rect, world[i].rect) << i;
  }
}

TEST_F(ImageQueueSubimageTest, WithoutABandTheQuerySpansTheFramesOverTheRegion) {
  SubimageQuery query;
  query.polygon = Region();
  query.band_margin_m = 0.5;
  const SubimageSelection selection = FramesSeeing(*queue_, query);
  ASSERT_TRUE(selection.band.has_value());
  // The ground is z = 0 (ranges quantised to 1 cm).
  EXPECT_NEAR(selection.band->min_m, -0.5, 0.02);
  EXPECT_NEAR(selection.band->max_m, 0.5, 0.02);
  EXPECT_THAT(Ids(selection.frames), ElementsAre(2, 3));

  query.polygon = core::Polygon2{{{500, 0}, {501, 0}, {501, 1}}};
  const SubimageSelection nowhere = FramesSeeing(*queue_, query);
  EXPECT_FALSE(nowhere.band.has_value());
  EXPECT_TRUE(nowhere.frames.empty());
}

TEST_F(ImageQueueSubimageTest, SelectingReadsNoPixelsAndLoadingFillsThem) {
  SubimageQuery query;
  query.polygon = Region();
  query.band = core::ElevationBand{-0.3, 0.3};
  SubimageSelection selection = queue_->SelectSubimages(query);
  ASSERT_EQ(selection.frames.size(), 2u);
  for (const FrameSubimage& s : selection.frames) EXPECT_EQ(s.frame, nullptr);
  const std::vector<FrameSubimage> loaded = queue_->LoadSubimages(std::move(selection.frames));
  EXPECT_THAT(Ids(loaded), ElementsAre(2, 3));
}

TEST(ImageQueueSubimage, FramesReloadedFromTheStoreAreIndexed) {
  ::locus::testing::TempDir dir;
  const std::string spec = "rocksdb:" + dir.path() + "/store";
  {
    auto queue = ImageQueue::Create(storage::OpenFrameStore(spec).value());
    ASSERT_THAT(queue, IsOk());
    for (int id = 1; id <= 5; ++id) ASSERT_THAT((*queue)->Ingest(FrameAt(id)), IsOk());
  }
  auto queue = ImageQueue::Create(storage::OpenFrameStore(spec).value());
  ASSERT_THAT(queue, IsOk());
  const core::Polygon2 region{{{11.5, -0.5}, {12.5, -0.5}, {12.5, 0.5}, {11.5, 0.5}}};
  EXPECT_EQ(FramesSeeing(**queue, region, {-0.3, 0.3}, "", 0).size(), 2u);
  // A duplicate is not indexed twice.
  ASSERT_THAT((*queue)->Ingest(FrameAt(2)), IsOk());
  EXPECT_EQ(FramesSeeing(**queue, region, {-0.3, 0.3}, "", 0).size(), 2u);
}

TEST(ImageQueueSubimage, FramesTheStoreReclaimsLeaveTheIndex) {
  // Retention of 3 frames: ingesting 1..5 (oldest acquisition last: 5 is
  // the oldest) reclaims by acquisition time.
  auto queue = ImageQueue::Create(
      storage::OpenFrameStore("memory", {storage::RetentionPolicy{.max_frames = 3}}).value());
  ASSERT_THAT(queue, IsOk());
  for (int id = 5; id >= 1; --id) ASSERT_THAT((*queue)->Ingest(FrameAt(id)), IsOk());
  EXPECT_EQ((*queue)->size(), 3u);
  const core::Polygon2 region{{{11.5, -0.5}, {12.5, -0.5}, {12.5, 0.5}, {11.5, 0.5}}};
  std::vector<uint64_t> ids;
  for (const FrameSubimage& s : FramesSeeing(**queue, region, {-0.3, 0.3}, "", 0)) {
    ids.push_back(s.frame->frame.frame_id);
  }
  // Frames 4 and 5 (the oldest) are gone; 3 and 2 still see the region.
  EXPECT_THAT(ids, ElementsAre(2, 3));
  const core::Polygon2 far{{{21.5, -0.5}, {22.5, -0.5}, {22.5, 0.5}, {21.5, 0.5}}};
  EXPECT_TRUE(FramesSeeing(**queue, far, {-0.3, 0.3}, "", 0).empty())
      << "only frames 4 and 5 saw x = 22";
}

}  // namespace
}  // namespace locus::server
