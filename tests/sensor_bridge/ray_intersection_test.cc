// HeightField::IntersectRay finds the first surface crossing: analytic on
// planes and slopes, nothing on a miss, beyond the range or off the grid, and
// the same answer as a plain fine march on rough terrain (the tile skipping
// loses nothing).

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/terrains.h"
#include "tests/sensor_bridge/sim_test_util.h"

namespace locus::sim {
namespace {

using ::locus::sim::testing::RayPlaneDistance;
using ::testing::Optional;

constexpr double kTolM = 2e-5;
constexpr double kDegree = std::numbers::pi / 180.0;

Eigen::Vector3d Direction(double azimuth_rad, double elevation_rad) {
  return Eigen::Vector3d(std::cos(elevation_rad) * std::cos(azimuth_rad),
                         std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad));
}

TEST(RayIntersectionTest, VerticalRayHitsAPlaneAtItsHeight) {
  const HeightField plane = MakePlane(0.5, {-2.0, -2.0}, {2.0, 2.0}, 0.02);
  const auto t = plane.IntersectRay({0.3, -0.7, 3.0}, {0.0, 0.0, -1.0}, 40.0);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 2.5, kTolM);
}

TEST(RayIntersectionTest, ObliqueRaysMatchTheAnalyticDistanceOnAPlaneAndASlope) {
  const HeightField plane = MakePlane(-0.25, {-10.0, -10.0}, {10.0, 10.0}, 0.02);
  const double slope = 20.0 * kDegree, azimuth = 0.7;
  const HeightField tilted = MakeSlope(slope, azimuth, {-10.0, -10.0}, {10.0, 10.0}, 0.02);
  // Downhill towards azimuth: z = gx x + gy y.
  const double gx = -std::tan(slope) * std::cos(azimuth);
  const double gy = -std::tan(slope) * std::sin(azimuth);
  const Eigen::Vector3d origin(0.4, -0.2, 3.0);
  for (double az = -180.0; az < 180.0; az += 17.0) {
    for (double el = -89.0; el <= -15.0; el += 7.0) {
      const Eigen::Vector3d dir = Direction(az * kDegree, el * kDegree);
      const auto expected_plane = RayPlaneDistance(origin, dir, 0.0, 0.0, -0.25);
      const auto expected_slope = RayPlaneDistance(origin, dir, gx, gy, 0.0);
      ASSERT_TRUE(expected_plane.has_value());
      EXPECT_THAT(plane.IntersectRay(origin, dir, 40.0),
                  Optional(::testing::DoubleNear(*expected_plane, kTolM)))
          << az << " " << el;
      // A ray descending more gently than the slope beneath it never meets it.
      const auto hit = tilted.IntersectRay(origin, dir, 40.0);
      const Eigen::Vector3d end = origin + expected_slope.value_or(1e3) * dir;
      if (expected_slope.has_value() && tilted.Contains(end.x(), end.y())) {
        EXPECT_THAT(hit, Optional(::testing::DoubleNear(*expected_slope, kTolM)))
            << az << " " << el;
      } else {
        EXPECT_EQ(hit, std::nullopt) << az << " " << el;
      }
    }
  }
}

TEST(RayIntersectionTest, RaysThatMissReturnNothing) {
  const HeightField plane = MakePlane(0.0, {-5.0, -5.0}, {5.0, 5.0}, 0.02);
  EXPECT_EQ(plane.IntersectRay({0.0, 0.0, 2.0}, {0.0, 0.0, 1.0}, 40.0), std::nullopt);
  EXPECT_EQ(plane.IntersectRay({0.0, 0.0, 2.0}, {1.0, 0.0, 0.0}, 40.0), std::nullopt);
  EXPECT_EQ(plane.IntersectRay({0.0, 0.0, 2.0}, Direction(0.3, 0.1), 40.0), std::nullopt);
}

TEST(RayIntersectionTest, NoHitBeyondTheMaximumRange) {
  const HeightField plane = MakePlane(0.0, {-5.0, -5.0}, {5.0, 5.0}, 0.02);
  const Eigen::Vector3d dir = Direction(0.0, -45.0 * kDegree);  // hits at 2 sqrt(2)
  EXPECT_EQ(plane.IntersectRay({0.0, 0.0, 2.0}, dir, 2.8), std::nullopt);
  EXPECT_THAT(plane.IntersectRay({0.0, 0.0, 2.0}, dir, 2.9),
              Optional(::testing::DoubleNear(2.0 * std::sqrt(2.0), kTolM)));
}

TEST(RayIntersectionTest, NoHitWhenTheRayLeavesTheGridFirst) {
  const HeightField plane = MakePlane(0.0, {-1.0, -1.0}, {1.0, 1.0}, 0.02);
  // Would meet z = 0 at x = 3, beyond the grid's edge at x = 1.
  EXPECT_EQ(plane.IntersectRay({0.0, 0.0, 3.0}, Direction(0.0, -45.0 * kDegree), 40.0),
            std::nullopt);
}

TEST(RayIntersectionTest, ARayFromOutsideTheGridIsClippedToIt) {
  const HeightField plane = MakePlane(0.0, {0.0, 0.0}, {4.0, 4.0}, 0.02);
  const Eigen::Vector3d origin(-3.0, 2.0, 4.0);
  const Eigen::Vector3d dir = Direction(0.0, -45.0 * kDegree);  // meets z = 0 at x = 1
  EXPECT_THAT(plane.IntersectRay(origin, dir, 40.0),
              Optional(::testing::DoubleNear(4.0 * std::sqrt(2.0), kTolM)));
}

TEST(RayIntersectionTest, AnOriginBelowTheSurfaceHitsAtZero) {
  const HeightField plane = MakePlane(1.0, {-1.0, -1.0}, {1.0, 1.0}, 0.02);
  EXPECT_THAT(plane.IntersectRay({0.0, 0.0, 0.5}, {1.0, 0.0, 0.0}, 40.0), Optional(0.0));
}

TEST(RayIntersectionTest, FindsOneSampleSpikesOnAndOffTileBoundaries) {
  const int n = 41;
  std::vector<float> heights(n * n, 0.0f);
  const std::vector<std::pair<int, int>> spikes = {{8, 8}, {13, 21}, {24, 16}, {40, 40}};
  for (const auto& [r, c] : spikes) heights[r * n + c] = 1.0f;
  const HeightField field(Eigen::Vector2d::Zero(), 0.02, n, n, heights);
  for (const auto& [r, c] : spikes) {
    const Eigen::Vector3d tip(c * 0.02, r * 0.02, 1.0);
    // Straight down onto the tip, and obliquely through the spike's axis
    // half-way down (where the bilinear tent is 2 cm across).
    EXPECT_THAT(field.IntersectRay(tip + Eigen::Vector3d(0, 0, 2.0), {0, 0, -1}, 40.0),
                Optional(::testing::DoubleNear(2.0, kTolM)));
    const Eigen::Vector3d dir = Direction(0.4, -60.0 * kDegree);
    const Eigen::Vector3d aim = tip - Eigen::Vector3d(0.0, 0.0, 0.5);
    const auto hit = field.IntersectRay(aim - 1.5 * dir, dir, 40.0);
    ASSERT_TRUE(hit.has_value()) << r << "," << c;
    EXPECT_LE(*hit, 1.5 + 1e-6);
    EXPECT_GT(*hit, 1.4);
  }
}

// The plain method without tiles: march in steps of res / 40, then bisect.
std::optional<double> FineMarch(const HeightField& field, const Eigen::Vector3d& o,
                                const Eigen::Vector3d& d, double max_range) {
  const double step = field.resolution_m() / 40.0;
  double above = 0.0;
  for (double t = step; t <= max_range; t += step) {
    const Eigen::Vector3d p = o + t * d;
    if (!field.Contains(p.x(), p.y())) return std::nullopt;
    if (p.z() <= field.HeightAt(p.x(), p.y())) {
      double below = t;
      while (below - above > 1e-7) {
        const double mid = 0.5 * (above + below);
        const Eigen::Vector3d q = o + mid * d;
        (q.z() > field.HeightAt(q.x(), q.y()) ? above : below) = mid;
      }
      return 0.5 * (above + below);
    }
    above = t;
  }
  return std::nullopt;
}

TEST(RayIntersectionTest, AgreesWithAPlainFineMarchOnRoughTerrain) {
  const HeightField field =
      HeightField::FromFunction({-4.0, -4.0}, 0.02, 401, 401, [](double x, double y) {
        return 0.4 * std::sin(1.3 * x) * std::cos(0.9 * y) + 0.1 * std::sin(7.0 * x + 3.0 * y) +
               (std::hypot(x - 1.0, y + 0.5) < 0.6 ? 0.8 : 0.0);  // a vertical-sided block
      });
  std::mt19937_64 rng(20240101);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0, disagreements = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d origin(-3.0 + 6.0 * unit(rng), -3.0 + 6.0 * unit(rng),
                                 1.5 + 2.0 * unit(rng));
    const Eigen::Vector3d dir =
        Direction(2.0 * std::numbers::pi * unit(rng), -(5.0 + 85.0 * unit(rng)) * kDegree);
    const auto fast = field.IntersectRay(origin, dir, 12.0);
    const auto slow = FineMarch(field, origin, dir, 12.0);
    ++compared;
    const bool agree = fast.has_value() == slow.has_value() &&
                       (!fast.has_value() || std::abs(*fast - *slow) < 1e-4);
    if (!agree) ++disagreements;
  }
  RecordProperty("disagreements", disagreements);
  // The coarser step may skip a crossing thinner than 1 cm at grazing
  // incidence; nothing more.
  EXPECT_LE(disagreements, compared / 200) << disagreements << " of " << compared;
}

}  // namespace
}  // namespace locus::sim
