// The scan-line rasteriser marks exactly the cells whose centres lie inside
// the polygon, for convex and concave polygons alike.

#include <random>

#include "core/grid_geometry.h"
#include "core/polygon.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

// Reference: crossing-number test per point (the slow way).
bool Inside(const Polygon2& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  const auto& v = polygon.vertices_m;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() <= p.y()) != (v[j].y() <= p.y()) &&
        p.x() < v[j].x() + (p.y() - v[j].y()) * (v[i].x() - v[j].x()) / (v[i].y() - v[j].y())) {
      inside = !inside;
    }
  }
  return inside;
}

// A star-shaped (generally concave) polygon around a centre.
Polygon2 RandomStar(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> radius(0.3, 2.0), centre(-3.0, 3.0);
  const Eigen::Vector2d c(centre(rng), centre(rng));
  const int n = std::uniform_int_distribution<int>(3, 12)(rng);
  Polygon2 polygon;
  for (int i = 0; i < n; ++i) {
    const double angle = 2 * M_PI * i / n;
    polygon.vertices_m.push_back(c +
                                 radius(rng) * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
  return polygon;
}

TEST(PolygonRasterizer, MatchesPointInPolygonOnRandomConcavePolygons) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Polygon2 polygon = RandomStar(rng);
    ASSERT_THAT(ValidatePolygon(polygon, "polygon"), IsOk());
    const double resolution = std::uniform_real_distribution<double>(0.013, 0.2)(rng);
    auto grid = GridCoveringPolygon(polygon, resolution, 10'000'000);
    ASSERT_THAT(grid, IsOk());
    const std::vector<uint8_t> mask = RasterizePolygon(polygon, *grid);
    int inside_cells = 0;
    for (int r = 0; r < grid->rows; ++r) {
      for (int c = 0; c < grid->cols; ++c) {
        const bool expected = Inside(polygon, grid->CellCenter(r, c));
        ASSERT_EQ(mask[grid->Index(r, c)] != 0, expected)
            << "trial " << trial << " cell " << r << "," << c;
        inside_cells += expected;
      }
    }
    EXPECT_GT(inside_cells, 0);
  }
}

TEST(PolygonRasterizer, UnitSquareAt25cmHas16Cells) {
  const Polygon2 square{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
  auto grid = GridCoveringPolygon(square, 0.25, 1000);
  ASSERT_THAT(grid, IsOk());
  EXPECT_EQ(grid->rows, 4);
  EXPECT_EQ(grid->cols, 4);
  const std::vector<uint8_t> mask = RasterizePolygon(square, *grid);
  EXPECT_EQ(std::count(mask.begin(), mask.end(), 1), 16);
}

TEST(GridCoveringPolygon, CornersSnapToMultiplesOfTheResolution) {
  const Polygon2 triangle{{{0.13, -0.41}, {2.02, 0.3}, {0.5, 1.77}}};
  auto grid = GridCoveringPolygon(triangle, 0.1, 1000);
  ASSERT_THAT(grid, IsOk());
  EXPECT_NEAR(grid->origin_m.x(), 0.1, 1e-12);
  EXPECT_NEAR(grid->origin_m.y(), -0.5, 1e-12);
  EXPECT_GE(grid->origin_m.x() + grid->cols * 0.1, 2.02);
  EXPECT_GE(grid->origin_m.y() + grid->rows * 0.1, 1.77);
}

TEST(GridCoveringPolygon, RejectsBadResolutionAndHugeGrids) {
  const Polygon2 square{{{0, 0}, {100, 0}, {100, 100}, {0, 100}}};
  EXPECT_THAT(GridCoveringPolygon(square, 0.0, 1000),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("resolution_m")));
  EXPECT_THAT(GridCoveringPolygon(square, -1.0, 1000),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("resolution_m")));
  EXPECT_THAT(GridCoveringPolygon(square, 0.01, 1000),
              StatusIs(absl::StatusCode::kResourceExhausted));
}

TEST(ValidatePolygon, NamesTheFieldForTooFewOrBadVertices) {
  EXPECT_THAT(ValidatePolygon(Polygon2{{{0, 0}, {1, 0}}}, "polygon"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("polygon")));
  EXPECT_THAT(ValidatePolygon(Polygon2{{{0, 0}, {1, 0}, {2, 0}}}, "polygon"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("no area")));
  EXPECT_THAT(ValidatePolygon(Polygon2{{{0, 0}, {1, NAN}, {2, 1}}}, "polygon"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("polygon[1]")));
}

}  // namespace
}  // namespace locus::core
