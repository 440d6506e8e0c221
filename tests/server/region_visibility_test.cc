// Which stored frames a watch rebuilds for: internal::FrameSeesRegion on
// frames of a flat ground plane whose view is known (1.1 m to 9 m ahead of
// the body, 30 degrees either side).

#include "server/internal/region_visibility.h"

#include <cmath>

#include "core/preprocessed_frame.h"
#include "gtest/gtest.h"
#include "tests/server/test_frames.h"

namespace locus::server::internal {
namespace {

using testing::MakePlaneFrame;
using testing::PlaneFrameOptions;

core::PreprocessedFrame Frame(double body_x_m, double body_yaw_rad = 0.0) {
  PlaneFrameOptions options;
  options.body_position_m.x() = body_x_m;
  options.body_yaw_rad = body_yaw_rad;
  return core::PreprocessFrame(MakePlaneFrame(options)).value();
}

// A 1 m square centred at (x, 0) in the world.
core::MapSpec Square(double centre_x_m) {
  core::MapSpec spec;
  spec.polygon.vertices_m = {{centre_x_m - 0.5, -0.5},
                             {centre_x_m + 0.5, -0.5},
                             {centre_x_m + 0.5, 0.5},
                             {centre_x_m - 0.5, 0.5}};
  spec.resolution_m = 0.1;
  return spec;
}

TEST(RegionVisibilityTest, RegionInViewIsSeen) {
  EXPECT_TRUE(FrameSeesRegion(Frame(0.0), Square(2.5), 0.5));
  EXPECT_TRUE(FrameSeesRegion(Frame(0.0), Square(8.0), 0.5));
}

TEST(RegionVisibilityTest, RegionBehindFarAwayOrBesideTheViewIsNotSeen) {
  EXPECT_FALSE(FrameSeesRegion(Frame(0.0, M_PI), Square(2.5), 0.5));  // looking back
  EXPECT_FALSE(FrameSeesRegion(Frame(100.0), Square(2.5), 0.5));      // far ahead of it
  EXPECT_FALSE(FrameSeesRegion(Frame(0.0), Square(-3.0), 0.5));       // behind the body
  EXPECT_FALSE(FrameSeesRegion(Frame(0.0), Square(30.0), 0.5));       // beyond the last return
}

TEST(RegionVisibilityTest, ABandAboveEveryRayIsNotSeen) {
  core::MapSpec spec = Square(2.5);
  spec.band = core::ElevationBand{5.0, 6.0};  // above the sensor, which looks down
  EXPECT_FALSE(FrameSeesRegion(Frame(0.0), spec, 0.5));
  spec.band = core::ElevationBand{-0.5, 0.5};
  EXPECT_TRUE(FrameSeesRegion(Frame(0.0), spec, 0.5));
}

TEST(RegionVisibilityTest, TheRegionIsPlacedByItsMapFrame) {
  // The square 2.5 m ahead of a body at x = 50 is in view of a frame there.
  core::MapSpec spec = Square(2.5);
  spec.map_in_world = core::PoseFromTranslationRpy(Eigen::Vector3d(50.0, 0.0, 1.0), 0, 0, 0);
  EXPECT_TRUE(FrameSeesRegion(Frame(50.0), spec, 0.5));
  EXPECT_FALSE(FrameSeesRegion(Frame(0.0), spec, 0.5));
}

TEST(RegionVisibilityTest, AFrameWithNoValidPixelSeesNothing) {
  core::PreprocessedFrame frame = Frame(0.0);
  frame.valid_pixels = 0;
  EXPECT_FALSE(FrameSeesRegion(frame, Square(2.5), 0.5));
}

}  // namespace
}  // namespace locus::server::internal
