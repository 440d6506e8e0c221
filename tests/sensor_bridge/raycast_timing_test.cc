// Ray-casting one 256 x 256 frame of the 2 cm obstacle course takes well
// under half a second on one core (asserted in optimised builds only).

#include <chrono>
#include <cstdio>
#include <string>

#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"

namespace locus::sim {
namespace {

TEST(RaycastTimingTest, ObstacleCourseFrameCastsWellUnderHalfASecond) {
  SimulatedWalk walk = MakeScenarioWalk(Scenario::kObstacleCourse, 0.1, 1);
  constexpr int kFrames = 10;
  double total_s = 0.0, worst_s = 0.0;
  for (int i = 0; i < kFrames; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const core::RangeFrame frame = walk.NextFrame();
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(frame.range_counts.size(), 256u * 256u);
    total_s += s;
    worst_s = std::max(worst_s, s);
  }
  const double mean_s = total_s / kFrames;
  std::printf("obstacle course 256x256 frame: mean %.1f ms, worst %.1f ms\n", 1e3 * mean_s,
              1e3 * worst_s);
  RecordProperty("mean_frame_ms", std::to_string(1e3 * mean_s));
  RecordProperty("worst_frame_ms", std::to_string(1e3 * worst_s));
#ifdef NDEBUG
  EXPECT_LT(worst_s, 0.5);
#endif
}

}  // namespace
}  // namespace locus::sim
