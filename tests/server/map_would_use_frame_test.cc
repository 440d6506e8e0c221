// Which stored frames make a watch rebuild: internal::MapWouldUseFrame on
// frames of a flat ground plane whose view is known (1.1 m to 9 m ahead of
// the body, 30 degrees either side), in a real ImageQueue.

#include <cmath>
#include <memory>
#include <string>

#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "server/image_queue.h"
#include "server/internal/map_job.h"
#include "storage/frame_store.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server::internal {
namespace {

using ::locus::testing::IsOk;
using testing::MakePlaneFrame;
using testing::PlaneFrameOptions;

constexpr double kBandMarginM = 0.5;

class MapWouldUseFrameTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<ImageQueue>> queue =
        ImageQueue::Create(storage::OpenFrameStore("memory").value());
    ASSERT_THAT(queue, IsOk());
    queue_ = *std::move(queue);
  }

  // Stores frame `id` of the body at (x, 0) with heading `yaw_rad`.
  storage::FrameKey Store(uint64_t id, double body_x_m, double yaw_rad = 0.0) {
    PlaneFrameOptions options;
    options.frame_id = id;
    options.acquired_ns = static_cast<int64_t>(id) * 1'000'000'000;
    options.body_position_m.x() = body_x_m;
    options.body_yaw_rad = yaw_rad;
    EXPECT_THAT(queue_->Ingest(MakePlaneFrame(options)), IsOk());
    return {options.source_id, id};
  }

  // A WORLD request for the 1 m square centred at (x, 0).
  static proto::ParsedMapRequest Square(double centre_x_m) {
    proto::ParsedMapRequest request;
    request.spec.polygon.vertices_m = {{centre_x_m - 0.5, -0.5},
                                       {centre_x_m + 0.5, -0.5},
                                       {centre_x_m + 0.5, 0.5},
                                       {centre_x_m - 0.5, 0.5}};
    request.spec.resolution_m = 0.1;
    request.reference_frame = v1::REFERENCE_FRAME_WORLD;
    return request;
  }

  bool WouldUse(const proto::ParsedMapRequest& request, const storage::FrameKey& key) {
    return MapWouldUseFrame(request, *queue_, key, kBandMarginM, MapBudget{}.max_frames);
  }

  std::unique_ptr<ImageQueue> queue_;
};

TEST_F(MapWouldUseFrameTest, AFrameThatSeesTheRegionIsUsed) {
  const storage::FrameKey key = Store(1, 0.0);
  EXPECT_TRUE(WouldUse(Square(2.5), key));
  EXPECT_TRUE(WouldUse(Square(8.0), key));
}

TEST_F(MapWouldUseFrameTest, AFrameLookingAwayOrFarOffIsNot) {
  const storage::FrameKey back = Store(1, 0.0, M_PI);
  const storage::FrameKey far = Store(2, 100.0);
  EXPECT_FALSE(WouldUse(Square(2.5), back));
  EXPECT_FALSE(WouldUse(Square(2.5), far));
  const storage::FrameKey ahead = Store(3, 0.0);
  EXPECT_FALSE(WouldUse(Square(-3.0), ahead));  // behind the body
  EXPECT_FALSE(WouldUse(Square(30.0), ahead));  // beyond the last return
}

TEST_F(MapWouldUseFrameTest, ABandAboveEveryRayIsNotSeen) {
  const storage::FrameKey key = Store(1, 0.0);
  proto::ParsedMapRequest request = Square(2.5);
  request.spec.band = core::ElevationBand{5.0, 6.0};  // above the sensor, which looks down
  EXPECT_FALSE(WouldUse(request, key));
  request.spec.band = core::ElevationBand{-0.5, 0.5};
  EXPECT_TRUE(WouldUse(request, key));
}

TEST_F(MapWouldUseFrameTest, OnlyTheNewestMaxImagesAreUsed) {
  const storage::FrameKey older = Store(1, 0.0);
  const storage::FrameKey newer = Store(2, 0.1);
  proto::ParsedMapRequest request = Square(2.5);
  request.spec.max_images = 1;
  EXPECT_TRUE(WouldUse(request, newer));
  EXPECT_FALSE(WouldUse(request, older));
}

TEST_F(MapWouldUseFrameTest, BodyCurrentPlacesTheRegionAtTheNewestBody) {
  const storage::FrameKey at_origin = Store(1, 0.0);
  const storage::FrameKey at_fifty = Store(2, 50.0);
  proto::ParsedMapRequest request = Square(2.5);  // 2.5 m ahead of the body
  request.reference_frame = v1::REFERENCE_FRAME_BODY_CURRENT;
  EXPECT_TRUE(WouldUse(request, at_fifty));
  EXPECT_FALSE(WouldUse(request, at_origin));
}

TEST_F(MapWouldUseFrameTest, FramesOfAnotherSourceAreNotUsed) {
  const storage::FrameKey key = Store(1, 0.0);
  proto::ParsedMapRequest request = Square(2.5);
  request.source_id = "other-scanner";
  EXPECT_FALSE(WouldUse(request, key));
}

}  // namespace
}  // namespace locus::server::internal
