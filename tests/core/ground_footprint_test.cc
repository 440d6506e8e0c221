// A frame's ground footprint (core/ground_footprint.h) contains the x-y of
// every measured ray, from the sensor to each valid return, and exceeds the
// convex hull of those points by little; the overlap test agrees with the
// geometry of convex and concave polygons.

#include "core/ground_footprint.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/preprocessed_frame.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/core/analytic_plane_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::IsOk;

double Area(const Polygon2& polygon) {
  const auto& v = polygon.vertices_m;
  double twice = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % v.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

// Inside or within 1 um of a counter-clockwise convex polygon.
bool InsideConvex(const Polygon2& convex, const Eigen::Vector2d& p) {
  const auto& v = convex.vertices_m;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d edge = v[(i + 1) % v.size()] - v[i];
    const Eigen::Vector2d to_p = p - v[i];
    if (edge.x() * to_p.y() - edge.y() * to_p.x() < -1e-6 * edge.norm()) return false;
  }
  return true;
}

void ExpectFootprintHoldsEveryRay(const PreprocessedFrame& frame) {
  const GroundFootprint footprint = ComputeGroundFootprint(frame);
  ASSERT_FALSE(footprint.empty());
  EXPECT_LE(footprint.polygon_world.vertices_m.size(), 16u);
  EXPECT_GT(Area(footprint.polygon_world), 0.0) << "counter-clockwise";
  const Eigen::Vector3d origin = frame.frame.sensor_in_world.translation();
  std::vector<Eigen::Vector2d> points{origin.head<2>()};
  int outside = 0;
  for (int r = 0; r < frame.range_m.rows; ++r) {
    for (int c = 0; c < frame.range_m.cols; ++c) {
      const float range = frame.range_m(r, c);
      if (std::isnan(range)) continue;
      const Eigen::Vector3d ray =
          frame.frame.sensor_in_world.linear() * frame.frame.scanner.RayForPixel(r, c);
      for (double f : {0.25, 0.5, 0.75, 1.0}) {
        const Eigen::Vector3d p = origin + f * range * ray;
        outside += !InsideConvex(footprint.polygon_world, p.head<2>());
      }
      points.push_back((origin + range * ray).head<2>());
    }
  }
  EXPECT_EQ(outside, 0);
  const double hull_area = Area(ConvexHull(points));
  const double footprint_area = Area(footprint.polygon_world);
  std::printf("footprint %.2f m^2, convex hull %.2f m^2 (ratio %.3f)\n", footprint_area, hull_area,
              footprint_area / hull_area);
  EXPECT_GE(footprint_area, hull_area * (1.0 - 1e-9));
  EXPECT_LE(footprint_area, hull_area * 1.15);
}

TEST(GroundFootprint, HoldsEveryMeasuredRayOfPlaneFrames) {
  for (int f = 0; f < 3; ++f) {
    auto frame = PreprocessFrame(::locus::testing::RenderPlaneFrame(
        ::locus::testing::AnalyticPlane{0.1 * f, 0.2 * f, 1.0 * f}, Eigen::Vector2d(2.0 * f, -f),
        0.7 * f, f + 1));
    ASSERT_THAT(frame, IsOk());
    ExpectFootprintHoldsEveryRay(*frame);
  }
}

TEST(GroundFootprint, HoldsEveryMeasuredRayOnTheObstacleCourse) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.05, 9);
  for (int f = 0; f < 2; ++f) {
    auto frame = PreprocessFrame(walk.NextFrame());
    ASSERT_THAT(frame, IsOk());
    ExpectFootprintHoldsEveryRay(*frame);
  }
}

TEST(GroundFootprint, FrameWithoutValidPixelsHasNone) {
  core::RangeFrame frame =
      ::locus::testing::RenderPlaneFrame(::locus::testing::AnalyticPlane{}, {0, 0}, 0.0, 1);
  std::fill(frame.reflectance.begin(), frame.reflectance.end(), 0);
  auto preprocessed = PreprocessFrame(frame);
  ASSERT_THAT(preprocessed, IsOk());
  const GroundFootprint footprint = ComputeGroundFootprint(*preprocessed);
  EXPECT_TRUE(footprint.empty());
  EXPECT_FALSE(FootprintMeetsPolygon(footprint, Polygon2{{{-1, -1}, {1, -1}, {1, 1}}}));
}

TEST(FootprintMeetsPolygon, AgreesWithTheGeometry) {
  const GroundFootprint square = FootprintOfPoints({{0, 0}, {2, 0}, {2, 2}, {0, 2}});
  const auto meets = [&](std::vector<Eigen::Vector2d> v) {
    return FootprintMeetsPolygon(square, Polygon2{std::move(v)});
  };
  EXPECT_TRUE(meets({{1, 1}, {5, 1}, {5, 5}})) << "overlap";
  EXPECT_TRUE(meets({{0.5, 0.5}, {1.5, 0.5}, {1.0, 1.5}})) << "polygon inside";
  EXPECT_TRUE(meets({{-5, -5}, {9, -5}, {9, 9}, {-5, 9}})) << "footprint inside";
  EXPECT_FALSE(meets({{3, 0}, {4, 0}, {4, 1}})) << "beside";
  EXPECT_FALSE(meets({{3, 3}, {4, 3}, {4, 4}})) << "diagonal, bounding boxes apart";
  // A concave L whose notch holds the footprint: its hull would meet it.
  EXPECT_FALSE(meets({{-1, -1}, {-0.5, -1}, {-0.5, 3}, {4, 3}, {4, 3.5}, {-1, 3.5}}));
}

TEST(FootprintMeetsPolygon, BoundingBoxesOverlappingIsNotEnough) {
  const GroundFootprint triangle = FootprintOfPoints({{0, 0}, {2, 0}, {0, 2}});
  EXPECT_FALSE(FootprintMeetsPolygon(triangle, Polygon2{{{1.6, 1.6}, {1.9, 1.6}, {1.9, 1.9}}}));
  EXPECT_TRUE(FootprintMeetsPolygon(triangle, Polygon2{{{0.6, 0.6}, {1.9, 0.6}, {1.9, 1.9}}}));
}

TEST(ConvexHull, DropsInteriorAndCollinearPoints) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::Vector2d> points{{-2, -2}, {2, -2}, {2, 2}, {-2, 2}, {0, -2}};
  for (int i = 0; i < 100; ++i) points.emplace_back(unit(rng), unit(rng));
  const Polygon2 hull = ConvexHull(points);
  ASSERT_EQ(hull.vertices_m.size(), 4u);
  EXPECT_DOUBLE_EQ(Area(hull), 16.0);
}

}  // namespace
}  // namespace locus::core
