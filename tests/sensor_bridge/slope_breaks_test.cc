// The breaks-of-slope terrains (issue 12) are one continuous surface whose
// slope breaks sharply: neighbouring samples never differ by more than the
// steepest facet allows (no step), and the slope changes by tens of degrees
// across a single grid cell somewhere.

#include "sensor_bridge/sim/slope_breaks.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gtest/gtest.h"

namespace locus::sim {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

struct SlopeStats {
  double steepest_rad = 0.0;       // between neighbouring samples along x or y
  double largest_break_rad = 0.0;  // change of slope over one sample along x or y
};

SlopeStats Measure(const HeightField& terrain) {
  SlopeStats stats;
  const double h = terrain.resolution_m();
  const auto z = [&](int r, int c) {
    return terrain.HeightAt(terrain.origin_m().x() + c * h, terrain.origin_m().y() + r * h);
  };
  for (int r = 1; r + 1 < terrain.rows(); r += 2) {
    for (int c = 1; c + 1 < terrain.cols(); c += 2) {
      for (const auto& [dr, dc] : {std::pair{0, 1}, std::pair{1, 0}}) {
        const double before = std::atan((z(r, c) - z(r - dr, c - dc)) / h);
        const double after = std::atan((z(r + dr, c + dc) - z(r, c)) / h);
        stats.steepest_rad = std::max({stats.steepest_rad, std::abs(before), std::abs(after)});
        stats.largest_break_rad = std::max(stats.largest_break_rad, std::abs(after - before));
      }
    }
  }
  return stats;
}

TEST(SlopeBreaks, CreaseFieldIsContinuousWithSharpCreases) {
  const HeightField field = MakeCreaseField(7);
  EXPECT_DOUBLE_EQ(field.resolution_m(), 0.05);
  const SlopeStats stats = Measure(field);
  // Two flanks of at most 32 degrees add to at most atan(2 tan 32) along an axis.
  EXPECT_LT(stats.steepest_rad, std::atan(2.0 * std::tan(32.0 * kDegree)));
  EXPECT_GT(stats.largest_break_rad, 30.0 * kDegree);
}

TEST(SlopeBreaks, CreaseFieldIsAFunctionOfItsSeed) {
  const HeightField a = MakeCreaseField(7), b = MakeCreaseField(7), c = MakeCreaseField(8);
  EXPECT_EQ(a.HeightAt(3.3, 1.7), b.HeightAt(3.3, 1.7));
  EXPECT_NE(a.HeightAt(3.3, 1.7), c.HeightAt(3.3, 1.7));
}

TEST(SlopeBreaks, TerracesClimbInTreadsAndRisers) {
  const HeightField terraces = MakeTerracedSlope();
  const SlopeStats stats = Measure(terraces);
  EXPECT_LT(stats.steepest_rad, 60.5 * kDegree);
  EXPECT_GT(stats.steepest_rad, 55.0 * kDegree);
  EXPECT_GT(stats.largest_break_rad, 50.0 * kDegree);
  EXPECT_EQ(terraces.HeightAt(2.0, 0.0), 0.0);
  // Mid-way along the eleventh tread: ten terraces of 0.3 m riser and a
  // 1.2 m tread at 3 degrees below, and half a tread.
  const double period_m = 1.2 + 0.3 / std::tan(60.0 * kDegree);
  EXPECT_NEAR(terraces.HeightAt(3.0 + 10 * period_m + 0.6, 5.0),
              10 * (0.3 + 1.2 * std::tan(3.0 * kDegree)) + 0.6 * std::tan(3.0 * kDegree), 0.005);
}

}  // namespace
}  // namespace locus::sim
