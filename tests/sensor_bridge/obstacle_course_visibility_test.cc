// The default walk over the obstacle course sees each large boulder, the
// ditch and the ramp between 1 and 9 m ahead of the body.

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/obstacle_course.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/sensor_bridge/sim_test_util.h"

namespace locus::sim {
namespace {

using ::locus::sim::testing::PixelIndex;
using ::locus::sim::testing::WorldRay;

// Which feature a world point lies on, or "" for the sand.
std::string FeatureAt(const ObstacleCourseLayout& layout, const Eigen::Vector3d& p) {
  for (std::size_t i = 0; i < layout.boulders.size(); ++i) {
    if (layout.boulders[i].HeightAboveBase(p.x(), p.y()).value_or(0.0) > 0.1) {
      return "boulder " + std::to_string(i);
    }
  }
  if (layout.ditch.DepthAt(p.x(), p.y()) > 0.4) return "ditch";
  if (layout.ramp.SurfaceAt(p.x(), p.y()).has_value()) return "ramp";
  return "";
}

TEST(ObstacleCourseVisibilityTest, DefaultWalkSeesEveryLargeFeatureOneToNineMetresAhead) {
  const ObstacleCourseLayout layout = MakeObstacleCourseLayout(1);
  const HeightField course = RenderObstacleCourse(layout);
  SimulatedWalk walk(course, WalkOptions{}, ScannerSimOptions{}, 1);
  std::map<std::string, int> pixels_seen;
  for (int step = 0; step < 62; ++step) {  // to x = 30.5 m
    const core::RangeFrame frame = walk.NextFrame();
    const Eigen::Vector3d origin = frame.sensor_in_world.translation();
    for (int r = 0; r < frame.scanner.rows; r += 2) {
      for (int c = 0; c < frame.scanner.cols; c += 2) {
        const std::size_t i = PixelIndex(frame.scanner, r, c);
        if (frame.reflectance[i] == 0) continue;
        const double range = frame.conversion.MetresFromCounts(frame.range_counts[i]);
        const Eigen::Vector3d p = origin + range * WorldRay(frame, r, c);
        const double ahead_m = (frame.robot.body_in_world.inverse() * p).x();
        if (ahead_m < 1.0 || ahead_m > 9.0) continue;
        const std::string feature = FeatureAt(layout, p);
        if (!feature.empty()) ++pixels_seen[feature];
      }
    }
    if (step == 0) {
      EXPECT_GT(pixels_seen["boulder 0"], 100) << "the first frame sees the first boulder";
    }
  }
  // The fixed features: boulders 0-4, the ditch and the ramp.
  for (const std::string feature :
       {"boulder 0", "boulder 1", "boulder 2", "boulder 3", "boulder 4", "ditch", "ramp"}) {
    EXPECT_GT(pixels_seen[feature], 200) << feature;
  }
}

}  // namespace
}  // namespace locus::sim
