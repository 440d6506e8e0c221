// The subimage rectangle of a region's prism (core/subimage.h), on
// generated frames with a known answer: every valid pixel whose 3-D point
// lies in the prism is inside the rectangle; on an analytic plane the
// rectangle is within 2 px of the extreme in-prism pixels; a prism out of
// view gives an empty rectangle, one that surrounds the sensor the whole
// image.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/preprocessed_frame.h"
#include "core/subimage.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/core/analytic_plane_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::IsOk;

// Pixel extremes of the valid pixels whose points lie in the prism.
struct InPrismPixels {
  int count = 0;
  int row_min = 1 << 30, row_max = -1, col_min = 1 << 30, col_max = -1;
  int outside_rect = 0;  // of those, not in the rectangle under test

  void Add(int r, int c, const PixelRect& rect) {
    ++count;
    row_min = std::min(row_min, r);
    row_max = std::max(row_max, r);
    col_min = std::min(col_min, c);
    col_max = std::max(col_max, c);
    if (!rect.Contains(r, c)) ++outside_rect;
  }
};

bool PointInPrism(const RegionPrism& prism, const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d p = prism.region_in_world.inverse() * p_world;
  return p.z() >= prism.band.min_m && p.z() <= prism.band.max_m &&
         PolygonContainsPoint(prism.polygon, p.head<2>());
}

InPrismPixels ScanPixels(const PreprocessedFrame& frame, const RegionPrism& prism,
                         const PixelRect& rect) {
  InPrismPixels out;
  const ScannerModel& scanner = frame.frame.scanner;
  for (int r = 0; r < scanner.rows; ++r) {
    for (int c = 0; c < scanner.cols; ++c) {
      const float range = frame.range_m(r, c);
      if (std::isnan(range)) continue;
      const Eigen::Vector3d p_world =
          frame.frame.sensor_in_world * (static_cast<double>(range) * scanner.RayForPixel(r, c));
      if (PointInPrism(prism, p_world)) out.Add(r, c, rect);
    }
  }
  return out;
}

// The same from the true plane z = 0 rather than the measured ranges (which
// are quantised to 1 cm and miss the masked bottom corners): every pixel
// whose ray meets the ground inside the prism.
InPrismPixels ScanLevelGround(const PreprocessedFrame& frame, const RegionPrism& prism,
                              const PixelRect& rect) {
  InPrismPixels out;
  const ScannerModel& scanner = frame.frame.scanner;
  const Eigen::Vector3d origin = frame.frame.sensor_in_world.translation();
  for (int r = 0; r < scanner.rows; ++r) {
    for (int c = 0; c < scanner.cols; ++c) {
      const Eigen::Vector3d ray = frame.frame.sensor_in_world.linear() * scanner.RayForPixel(r, c);
      if (ray.z() >= 0.0) continue;
      const Eigen::Vector3d p_world = origin + (-origin.z() / ray.z()) * ray;
      if (PointInPrism(prism, p_world)) out.Add(r, c, rect);
    }
  }
  return out;
}

// A random polygon around `centre` (world x-y): a rotated rectangle, a
// long thin strip, or a concave L, sizes 0.1 m to 40 m.
Polygon2 RandomPolygon(std::mt19937_64& rng, const Eigen::Vector2d& centre) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double yaw = 2.0 * M_PI * unit(rng);
  const Eigen::Rotation2Dd rotation(yaw);
  std::vector<Eigen::Vector2d> local;
  const int kind = static_cast<int>(unit(rng) * 3.0);
  if (kind == 0) {  // rectangle 0.1 - 5 m
    const double a = 0.1 + 4.9 * unit(rng), b = 0.1 + 4.9 * unit(rng);
    local = {{-a / 2, -b / 2}, {a / 2, -b / 2}, {a / 2, b / 2}, {-a / 2, b / 2}};
  } else if (kind == 1) {  // strip 5 - 40 m long, 0.05 - 0.5 m wide
    const double a = 5.0 + 35.0 * unit(rng), b = 0.05 + 0.45 * unit(rng);
    local = {{-a / 2, -b / 2}, {a / 2, -b / 2}, {a / 2, b / 2}, {-a / 2, b / 2}};
  } else {  // L, 0.5 - 6 m
    const double s = 0.5 + 5.5 * unit(rng);
    local = {{0, 0}, {s, 0}, {s, s / 3}, {s / 3, s / 3}, {s / 3, s}, {0, s}};
  }
  Polygon2 polygon;
  for (const Eigen::Vector2d& v : local) polygon.vertices_m.push_back(centre + rotation * v);
  return polygon;
}

absl::StatusOr<PreprocessedFrame> PlaneFrame(const ::locus::testing::AnalyticPlane& plane,
                                             const Eigen::Vector2d& body_xy, double yaw,
                                             uint64_t id) {
  return PreprocessFrame(::locus::testing::RenderPlaneFrame(plane, body_xy, yaw, id));
}

// Random prisms around random points in front of the body, in random region
// frames (level or tilted), against one frame.
void ExpectEveryInPrismPixelInside(const PreprocessedFrame& frame, uint64_t seed, int prisms,
                                   int* prisms_seen) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Pose3& body = frame.frame.robot.body_in_world;
  for (int i = 0; i < prisms; ++i) {
    // Around the ground: the body stands 2 m above it.
    const Eigen::Vector3d ahead_body(-3.0 + 16.0 * unit(rng), -8.0 + 16.0 * unit(rng), -2.0);
    const Eigen::Vector3d ahead_world = body * ahead_body;
    RegionPrism prism;
    const bool tilted = unit(rng) < 0.3;
    prism.region_in_world =
        tilted ? PoseFromTranslationRpy(Eigen::Vector3d(0, 0, body.translation().z() - 2.0),
                                        0.3 * (unit(rng) - 0.5), 0.3 * (unit(rng) - 0.5),
                                        2.0 * M_PI * unit(rng))
               : Pose3::Identity();
    const Eigen::Vector3d centre_region = prism.region_in_world.inverse() * ahead_world;
    prism.polygon = RandomPolygon(rng, centre_region.head<2>());
    const double ground_z = centre_region.z();
    prism.band.min_m = ground_z - 1.5 * unit(rng) - 0.01;
    prism.band.max_m = ground_z + 1.5 * unit(rng) + 0.01;
    ASSERT_THAT(ValidateRegionPrism(prism, "polygon", "band"), IsOk());
    SubimageOptions options;
    options.margin_px = 0;
    const PixelRect rect =
        SubimageRect(frame.frame.scanner, frame.frame.sensor_in_world, prism, options);
    const InPrismPixels pixels = ScanPixels(frame, prism, rect);
    if (pixels.count > 0) ++*prisms_seen;
    EXPECT_EQ(pixels.outside_rect, 0)
        << "prism " << i << " (seed " << seed << "): " << pixels.outside_rect << " of "
        << pixels.count << " in-prism pixels outside rect rows [" << rect.row_offset << ", "
        << rect.row_offset + rect.rows << ") cols [" << rect.col_offset << ", "
        << rect.col_offset + rect.cols << ")";
  }
}

TEST(SubimageRect, EveryValidPixelInThePrismIsInsideOnSlopedPlanes) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int seen = 0;
  for (int f = 0; f < 4; ++f) {
    ::locus::testing::AnalyticPlane plane{0.3 * f, 0.35 * unit(rng), 2.0 * M_PI * unit(rng)};
    auto frame = PlaneFrame(plane, Eigen::Vector2d(10.0 * unit(rng), 10.0 * unit(rng)),
                            2.0 * M_PI * unit(rng), f + 1);
    ASSERT_THAT(frame, IsOk());
    ExpectEveryInPrismPixelInside(*frame, 100 + f, 60, &seen);
  }
  // Most prisms are in view: the property is not vacuous.
  EXPECT_GT(seen, 80);
}

TEST(SubimageRect, EveryValidPixelInThePrismIsInsideOnTheObstacleCourse) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 5);
  int seen = 0;
  for (int f = 0; f < 3; ++f) {
    auto frame = PreprocessFrame(walk.NextFrame());
    ASSERT_THAT(frame, IsOk());
    ExpectEveryInPrismPixelInside(*frame, 200 + f, 60, &seen);
  }
  EXPECT_GT(seen, 60);
}

// On a level plane with a band 4 mm thick the prism is (nearly) the
// polygon on the ground, which the in-prism pixels fill: the rectangle
// (no margin) reaches at most 2 px beyond them on each side (1 px for the
// interpolation neighbour, 1 px for a pixel centre just inside).
TEST(SubimageRect, RectangleIsWithinTwoPixelsOfTheInPrismPixelsOnAPlane) {
  const ::locus::testing::AnalyticPlane plane{0.0, 0.0, 0.0};
  auto frame = PlaneFrame(plane, Eigen::Vector2d(0.0, 0.0), 0.0, 1);
  ASSERT_THAT(frame, IsOk());
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int tested = 0;
  int worst_px = 0;
  for (int i = 0; i < 80; ++i) {
    RegionPrism prism;
    // In view: 3-8 m ahead of the body, a few metres to the side.
    const Eigen::Vector2d centre(3.0 + 5.0 * unit(rng), -2.0 + 4.0 * unit(rng));
    prism.polygon = RandomPolygon(rng, centre);
    prism.band = {-0.002, 0.002};
    SubimageOptions options;
    options.margin_px = 0;
    const PixelRect rect =
        SubimageRect(frame->frame.scanner, frame->frame.sensor_in_world, prism, options);
    const InPrismPixels pixels = ScanLevelGround(*frame, prism, rect);
    ASSERT_EQ(pixels.outside_rect, 0) << "prism " << i;
    if (pixels.count == 0) continue;
    ++tested;
    // Where the polygon leaves the image the rectangle stops at the image
    // edge, as the pixels do.
    const int slack[4] = {
        pixels.row_min - rect.row_offset, rect.row_offset + rect.rows - 1 - pixels.row_max,
        pixels.col_min - rect.col_offset, rect.col_offset + rect.cols - 1 - pixels.col_max};
    for (int s : slack) {
      worst_px = std::max(worst_px, s);
      EXPECT_LE(s, 2) << "prism " << i << ": rect rows [" << rect.row_offset << ", "
                      << rect.row_offset + rect.rows << ") cols [" << rect.col_offset << ", "
                      << rect.col_offset + rect.cols << "), pixels rows [" << pixels.row_min << ", "
                      << pixels.row_max << "] cols [" << pixels.col_min << ", " << pixels.col_max
                      << "]";
    }
  }
  std::printf("%d prisms on a level plane: rectangle at most %d px beyond the in-prism pixels\n",
              tested, worst_px);
  EXPECT_GT(tested, 60);
}

class SubimageRectGeometry : public ::testing::Test {
 protected:
  void SetUp() override {
    auto frame = PlaneFrame(::locus::testing::AnalyticPlane{}, Eigen::Vector2d(0.0, 0.0), 0.0, 1);
    ASSERT_THAT(frame, IsOk());
    frame_ = *std::move(frame);
  }
  PixelRect Rect(const RegionPrism& prism, int margin_px = 1) const {
    SubimageOptions options;
    options.margin_px = margin_px;
    return SubimageRect(frame_.frame.scanner, frame_.frame.sensor_in_world, prism, options);
  }
  static RegionPrism Box(double x0, double y0, double x1, double y1, double z0, double z1) {
    return RegionPrism{Polygon2{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}}, ElevationBand{z0, z1}};
  }
  PreprocessedFrame frame_;
};

// The body is at the origin heading +x, the sensor 0.5 m ahead and 3.5 m up
// looking 55 degrees down: it sees the ground from about 1.5 m to 8 m ahead.
TEST_F(SubimageRectGeometry, PrismsOutOfViewGiveEmptyRectangles) {
  EXPECT_TRUE(Rect(Box(-6, -1, -4, 1, -0.5, 0.5)).empty()) << "behind the robot";
  EXPECT_TRUE(Rect(Box(3, 20, 5, 22, -0.5, 0.5)).empty()) << "far to the left";
  EXPECT_TRUE(Rect(Box(3, -22, 5, -20, -0.5, 0.5)).empty()) << "far to the right";
  EXPECT_TRUE(Rect(Box(0, -1, 1, 1, 10, 11)).empty()) << "above the sensor";
  EXPECT_TRUE(Rect(Box(-0.5, -0.5, 0.4, 0.5, -0.5, 0.5)).empty()) << "under the body";
  // The same in view is not empty.
  EXPECT_FALSE(Rect(Box(3, -1, 5, 1, -0.5, 0.5)).empty());
}

TEST_F(SubimageRectGeometry, PrismAroundTheSensorGivesTheWholeImage) {
  const PixelRect rect = Rect(Box(-10, -10, 10, 10, -5, 10));
  EXPECT_EQ(rect, (PixelRect{0, 0, frame_.frame.scanner.rows, frame_.frame.scanner.cols}));
}

// A prism from behind the robot to far ahead: part of it is behind the
// sensor, where nothing projects.
TEST_F(SubimageRectGeometry, PrismCrossingBehindTheSensorKeepsWhatIsInView) {
  const RegionPrism prism = Box(-20, -0.25, 20, 0.25, -0.1, 0.1);
  const PixelRect rect = Rect(prism, 0);
  ASSERT_FALSE(rect.empty());
  const InPrismPixels pixels = ScanPixels(frame_, prism, rect);
  EXPECT_GT(pixels.count, 0);
  EXPECT_EQ(pixels.outside_rect, 0);
  // The strip runs down the middle of the image, top to bottom.
  EXPECT_EQ(rect.row_offset, 0);
  EXPECT_EQ(rect.rows, frame_.frame.scanner.rows);
  EXPECT_LT(rect.cols, frame_.frame.scanner.cols / 4);
}

// A strip across the view whose corners all lie outside the image: its
// edges project as curves that bulge into it. Projecting only the vertices
// would find nothing.
TEST_F(SubimageRectGeometry, StripWhoseCornersAreOutOfViewStillShows) {
  const RegionPrism prism = Box(4.0, -40.0, 4.2, 40.0, -0.002, 0.002);
  const Pose3 world_in_sensor = frame_.frame.sensor_in_world.inverse();
  for (const Eigen::Vector2d& v : prism.polygon.vertices_m) {
    for (double z : {prism.band.min_m, prism.band.max_m}) {
      const auto q =
          frame_.frame.scanner.Project(world_in_sensor * Eigen::Vector3d(v.x(), v.y(), z));
      EXPECT_TRUE(!q || !frame_.frame.scanner.Contains(q->row, q->col));
    }
  }
  const PixelRect rect = Rect(prism, 0);
  const InPrismPixels pixels = ScanLevelGround(frame_, prism, rect);
  ASSERT_GT(pixels.count, 0);
  EXPECT_EQ(pixels.outside_rect, 0);
  EXPECT_EQ(rect.col_offset, 0);
  EXPECT_EQ(rect.cols, frame_.frame.scanner.cols);
  // Tight around the curved band of pixels it makes.
  EXPECT_LE(pixels.row_min - rect.row_offset, 2);
  EXPECT_LE(rect.row_offset + rect.rows - 1 - pixels.row_max, 2);
}

TEST_F(SubimageRectGeometry, MarginWidensEverySideAndClipsToTheImage) {
  const RegionPrism prism = Box(4, -0.5, 5, 0.5, -0.1, 0.1);
  const PixelRect tight = Rect(prism, 0);
  const PixelRect wide = Rect(prism, 3);
  ASSERT_FALSE(tight.empty());
  EXPECT_EQ(wide.row_offset, tight.row_offset - 3);
  EXPECT_EQ(wide.col_offset, tight.col_offset - 3);
  EXPECT_EQ(wide.rows, tight.rows + 6);
  EXPECT_EQ(wide.cols, tight.cols + 6);
  const PixelRect huge = Rect(prism, 1000);
  EXPECT_EQ(huge, (PixelRect{0, 0, frame_.frame.scanner.rows, frame_.frame.scanner.cols}));
}

TEST(ValidateRegionPrism, NamesTheFields) {
  RegionPrism prism{Polygon2{{{0, 0}, {1, 0}, {1, 1}}}, ElevationBand{0.0, 1.0}};
  EXPECT_THAT(ValidateRegionPrism(prism, "polygon_world", "band"), IsOk());
  RegionPrism bad_band = prism;
  bad_band.band = {1.0, 1.0};
  EXPECT_THAT(ValidateRegionPrism(bad_band, "polygon_world", "band"),
              ::locus::testing::StatusIs(absl::StatusCode::kInvalidArgument,
                                         ::testing::StartsWith("band:")));
  bad_band.band = {0.0, std::nan("")};
  EXPECT_THAT(ValidateRegionPrism(bad_band, "polygon_world", "band"),
              ::locus::testing::StatusIs(absl::StatusCode::kInvalidArgument,
                                         ::testing::StartsWith("band:")));
  RegionPrism bad_polygon = prism;
  bad_polygon.polygon.vertices_m.pop_back();
  EXPECT_THAT(ValidateRegionPrism(bad_polygon, "polygon_world", "band"),
              ::locus::testing::StatusIs(absl::StatusCode::kInvalidArgument,
                                         ::testing::StartsWith("polygon_world")));
}

}  // namespace
}  // namespace locus::core
