// On a flat plane and on a 20 degree slope, at noise 0 (12-bit quantisation
// only), every KNOWN cell is within 1 cm of the truth, and the cells in view
// are KNOWN.

#include <cmath>

#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/analytic_plane_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::AnalyticPlane;
using ::locus::testing::IsOk;
using ::locus::testing::RenderPlaneFrame;

struct PlaneCase {
  const char* name;
  AnalyticPlane plane;
  double body_yaw_rad;
};

class LocusSolverPlaneAccuracy : public ::testing::TestWithParam<PlaneCase> {};

TEST_P(LocusSolverPlaneAccuracy, EveryKnownCellWithin1cmOfTruth) {
  const PlaneCase& param = GetParam();
  auto frame = PreprocessFrame(RenderPlaneFrame(param.plane, {0.0, 0.0}, param.body_yaw_rad, 1));
  ASSERT_THAT(frame, IsOk());
  // A 3 m x 3 m patch 2-5 m ahead of the body, at 2.5 cm.
  MapSpec spec;
  const Eigen::Rotation2Dd yaw(param.body_yaw_rad);
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(2, -1.5), Eigen::Vector2d(5, -1.5),
                                        Eigen::Vector2d(5, 1.5), Eigen::Vector2d(2, 1.5)}) {
    spec.polygon.vertices_m.push_back(yaw * corner);
  }
  spec.resolution_m = 0.025;
  const PreprocessedFrame* frames[] = {&*frame};
  auto map = LocusSolver().Solve(spec, frames);
  ASSERT_THAT(map, IsOk());

  double worst = 0.0;
  int64_t known = 0, in_view = 0, in_view_known = 0;
  const std::vector<uint8_t> inside = RasterizePolygon(spec.polygon, map->grid);
  for (int r = 0; r < map->grid.rows; ++r) {
    for (int c = 0; c < map->grid.cols; ++c) {
      const std::size_t i = map->grid.Index(r, c);
      const Eigen::Vector2d xy = map->grid.CellCenter(r, c);
      const double truth = param.plane.HeightAt(xy.x(), xy.y());
      // A cell whose surface point images a pixel away from the border is in view.
      const auto pixel = frame->frame.scanner.Project(frame->world_in_sensor *
                                                      Eigen::Vector3d(xy.x(), xy.y(), truth));
      const bool visible = inside[i] && pixel && pixel->row >= 1 && pixel->col >= 1 &&
                           pixel->row <= frame->frame.scanner.rows - 2 &&
                           pixel->col <= frame->frame.scanner.cols - 2;
      const bool is_known = map->LabelAt(i) == CellLabel::kKnown;
      in_view += visible;
      in_view_known += visible && is_known;
      if (!is_known) continue;
      EXPECT_TRUE(inside[i]);
      worst = std::max(worst, std::abs(map->elevation_m[i] - truth));
      EXPECT_GT(map->stddev_m[i], 0.0f);
      ++known;
    }
  }
  EXPECT_LE(worst, 0.01) << param.name;
  // Unoccluded ground in view must be KNOWN.
  EXPECT_GE(in_view, 0.5 * 120 * 120) << param.name;
  EXPECT_GE(in_view_known, 0.995 * in_view) << param.name;
  EXPECT_EQ(map->stats.cells_occluded, 0);
  EXPECT_EQ(map->stats.subimages_used, 1);
  RecordProperty("worst_error_m", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(
    Planes, LocusSolverPlaneAccuracy,
    ::testing::Values(PlaneCase{"flat", {0.3, 0.0, 0.0}, 0.0},
                      PlaneCase{"flat_yawed", {-1.0, 0.0, 0.0}, 0.7},
                      PlaneCase{"slope20_uphill_ahead", {0.0, 20.0 * M_PI / 180.0, 0.0}, 0.0},
                      PlaneCase{"slope20_downhill_ahead", {0.0, 20.0 * M_PI / 180.0, M_PI}, 0.0},
                      PlaneCase{"slope20_sideways", {0.0, 20.0 * M_PI / 180.0, M_PI / 2}, 0.3}),
    [](const auto& info) { return std::string(info.param.name); });

// Frames declaring 10 cm of noise locate the surface by a line fitted to f
// around the crossing; f curves with the view angle, so a window spanning
// many of a coarse image's pixels would put the surface centimetres low.
// Exact ranges isolate that bias from the noise.
TEST(LocusSolverNoiseFit, FlatGroundMeanErrorUnder5mmOnCoarseAndFineImages) {
  const AnalyticPlane plane{0.3, 0.0, 0.0};
  for (int image_side_px : {64, 128, 256}) {
    auto frame = PreprocessFrame(RenderPlaneFrame(plane, {0.0, 0.0}, 0.0, 1, image_side_px, 0.10));
    ASSERT_THAT(frame, IsOk());
    MapSpec spec;
    spec.polygon.vertices_m = {{2, -1.5}, {5, -1.5}, {5, 1.5}, {2, 1.5}};
    spec.resolution_m = 0.05;
    const PreprocessedFrame* frames[] = {&*frame};
    auto map = LocusSolver().Solve(spec, frames);
    ASSERT_THAT(map, IsOk());
    double sum_error = 0.0;
    int64_t known = 0;
    for (std::size_t i = 0; i < map->grid.size(); ++i) {
      if (map->LabelAt(i) != CellLabel::kKnown) continue;
      sum_error += map->elevation_m[i] - plane.height_m;
      ++known;
    }
    ASSERT_GT(known, 0.5 * map->grid.size()) << image_side_px;
    EXPECT_NEAR(sum_error / known, 0.0, 0.005) << image_side_px << " px";
    RecordProperty("mean_error_m_" + std::to_string(image_side_px),
                   std::to_string(sum_error / known));
  }
}

TEST(LocusSolverLabels, CellsOutsideThePolygonOrTheFieldOfViewAreUnknown) {
  auto frame = PreprocessFrame(RenderPlaneFrame({0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, 1));
  ASSERT_THAT(frame, IsOk());
  // A triangle reaching behind the robot, where the scanner cannot see.
  MapSpec spec;
  spec.polygon.vertices_m = {{-4, -1}, {4, -1}, {4, 1}};
  spec.resolution_m = 0.1;
  const PreprocessedFrame* frames[] = {&*frame};
  auto map = LocusSolver().Solve(spec, frames);
  ASSERT_THAT(map, IsOk());
  for (int r = 0; r < map->grid.rows; ++r) {
    for (int c = 0; c < map->grid.cols; ++c) {
      const Eigen::Vector2d xy = map->grid.CellCenter(r, c);
      const auto label = map->LabelAt(map->grid.Index(r, c));
      // Behind the body (x < 0) is outside the field of view.
      if (xy.x() < 0.0) {
        EXPECT_EQ(label, CellLabel::kUnknown) << xy.transpose();
      }
      // Above the triangle's hypotenuse is outside the polygon.
      if (xy.y() > -1.0 + (xy.x() + 4.0) / 4.0 + 0.1) {
        EXPECT_EQ(label, CellLabel::kUnknown);
      }
    }
  }
  EXPECT_GT(map->stats.cells_known, 0);
  EXPECT_EQ(map->stats.cells_known + map->stats.cells_unknown + map->stats.cells_occluded,
            static_cast<int64_t>(map->grid.size()));
}

TEST(LocusSolverLabels, ConcavePolygonMapsItsArmsAndLeavesItsNotchUnknown) {
  auto frame = PreprocessFrame(RenderPlaneFrame({0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, 1));
  ASSERT_THAT(frame, IsOk());
  // A U open towards the robot, 2-5 m ahead: arms at |y| in [0.5, 1.5], the
  // notch between them from x = 2 to 4.
  MapSpec spec;
  spec.polygon.vertices_m = {{2.0, -1.5}, {5.0, -1.5}, {5.0, 1.5},  {2.0, 1.5},
                             {2.0, 0.5},  {4.0, 0.5},  {4.0, -0.5}, {2.0, -0.5}};
  spec.resolution_m = 0.05;
  const PreprocessedFrame* frames[] = {&*frame};
  auto map = LocusSolver().Solve(spec, frames);
  ASSERT_THAT(map, IsOk());
  int64_t notch = 0, arms = 0, arms_known = 0;
  for (int r = 0; r < map->grid.rows; ++r) {
    for (int c = 0; c < map->grid.cols; ++c) {
      const Eigen::Vector2d xy = map->grid.CellCenter(r, c);
      const std::size_t i = map->grid.Index(r, c);
      // Half a cell clear of the polygon's edges, either side.
      const double clear = 0.5 * spec.resolution_m + 1e-6;
      if (xy.x() > 2.0 + clear && xy.x() < 4.0 - clear && std::abs(xy.y()) < 0.5 - clear) {
        ++notch;
        EXPECT_EQ(map->LabelAt(i), CellLabel::kUnknown) << "notch cell " << xy.transpose();
      } else if (xy.x() > 2.0 + clear && xy.x() < 5.0 - clear && std::abs(xy.y()) > 0.5 + clear &&
                 std::abs(xy.y()) < 1.5 - clear) {
        ++arms;
        if (map->LabelAt(i) != CellLabel::kKnown) continue;
        ++arms_known;
        EXPECT_NEAR(map->elevation_m[i], 0.0, 0.01) << xy.transpose();
      }
    }
  }
  EXPECT_GT(notch, 500);
  EXPECT_GT(arms, 1000);
  EXPECT_EQ(arms_known, arms) << "cells of the arms in plain view";
}

TEST(LocusSolverFrames, NewestFrameDecidesAndMaxImagesCapsTheSearch) {
  // The same patch seen by an old frame of a plane at z = 0 and a new frame
  // of a plane at z = 0.2 (the scene changed): the newest decides.
  auto old_frame = PreprocessFrame(RenderPlaneFrame({0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, 1));
  auto new_frame = PreprocessFrame(RenderPlaneFrame({0.2, 0.0, 0.0}, {0.0, 0.0}, 0.0, 2));
  ASSERT_THAT(old_frame, IsOk());
  ASSERT_THAT(new_frame, IsOk());
  MapSpec spec;
  spec.polygon.vertices_m = {{3, -0.5}, {4, -0.5}, {4, 0.5}, {3, 0.5}};
  spec.resolution_m = 0.05;
  const PreprocessedFrame* newest_first[] = {&*new_frame, &*old_frame};
  auto map = LocusSolver().Solve(spec, newest_first);
  ASSERT_THAT(map, IsOk());
  ASSERT_GT(map->stats.cells_known, 0);
  for (std::size_t i = 0; i < map->grid.size(); ++i) {
    if (map->LabelAt(i) == CellLabel::kKnown) {
      ASSERT_NEAR(map->elevation_m[i], 0.2, 0.01);
    }
  }
  EXPECT_EQ(map->stats.images_examined, 2);
  EXPECT_EQ(map->stats.subimages_used, 1);

  const PreprocessedFrame* oldest_first[] = {&*old_frame, &*new_frame};
  spec.max_images = 1;
  auto capped = LocusSolver().Solve(spec, oldest_first);
  ASSERT_THAT(capped, IsOk());
  EXPECT_EQ(capped->stats.images_examined, 1);
  for (std::size_t i = 0; i < capped->grid.size(); ++i) {
    if (capped->LabelAt(i) == CellLabel::kKnown) {
      ASSERT_NEAR(capped->elevation_m[i], 0.0, 0.01);
    }
  }
}

TEST(LocusSolverFrames, TiltedMapFrameGivesElevationAlongItsOwnZ) {
  // A map frame rolled 10 degrees: the plane z = 0 appears as a tilted plane
  // whose height along the map's z is -y_map * tan(10 deg).
  auto frame = PreprocessFrame(RenderPlaneFrame({0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, 1));
  ASSERT_THAT(frame, IsOk());
  const double roll = 10.0 * M_PI / 180.0;
  MapSpec spec;
  spec.map_in_world = PoseFromTranslationRpy(Eigen::Vector3d(3.0, 0.0, 0.0), roll, 0.0, 0.0);
  spec.polygon.vertices_m = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  spec.resolution_m = 0.05;
  const PreprocessedFrame* frames[] = {&*frame};
  auto map = LocusSolver().Solve(spec, frames);
  ASSERT_THAT(map, IsOk());
  ASSERT_GT(map->stats.cells_known, 0.9 * map->grid.size());
  for (int r = 0; r < map->grid.rows; ++r) {
    for (int c = 0; c < map->grid.cols; ++c) {
      const std::size_t i = map->grid.Index(r, c);
      if (map->LabelAt(i) != CellLabel::kKnown) continue;
      // World z = y_map sin(roll) + z_map cos(roll) = 0.
      const double expected = -map->grid.CellCenter(r, c).y() * std::tan(roll);
      ASSERT_NEAR(map->elevation_m[i], expected, 0.012);
    }
  }
}

TEST(LocusSolverResolutions, OneCentimetreToOneMetreCellsAllMeetTheTruth) {
  const AnalyticPlane plane{0.1, 10.0 * M_PI / 180.0, 0.4};
  auto frame = PreprocessFrame(RenderPlaneFrame(plane, {0.0, 0.0}, 0.0, 1));
  ASSERT_THAT(frame, IsOk());
  const PreprocessedFrame* frames[] = {&*frame};
  for (double resolution_m : {0.01, 0.05, 0.25, 1.0}) {
    MapSpec spec;
    spec.polygon.vertices_m = {{1.5, -2.0}, {6.5, -2.0}, {6.5, 2.0}, {1.5, 2.0}};
    spec.resolution_m = resolution_m;
    auto map = LocusSolver().Solve(spec, frames);
    ASSERT_THAT(map, IsOk());
    EXPECT_NEAR(map->grid.resolution_m, resolution_m, 1e-12);
    int64_t known = 0;
    for (int r = 0; r < map->grid.rows; ++r) {
      for (int c = 0; c < map->grid.cols; ++c) {
        const std::size_t i = map->grid.Index(r, c);
        if (map->LabelAt(i) != CellLabel::kKnown) continue;
        const Eigen::Vector2d xy = map->grid.CellCenter(r, c);
        ASSERT_NEAR(map->elevation_m[i], plane.HeightAt(xy.x(), xy.y()), 0.01) << resolution_m;
        ++known;
      }
    }
    // Most of the 5 m x 4 m patch is in view at every resolution.
    EXPECT_GT(known, 0.5 * map->grid.size()) << resolution_m;
  }
}

TEST(ValidateMapSpec, NamesTheOffendingField) {
  MapSpec spec;
  spec.polygon.vertices_m = {{0, 0}, {1, 0}};
  spec.resolution_m = 0.1;
  EXPECT_NE(ValidateMapSpec(spec).message().find("polygon"), std::string::npos);
  spec.polygon.vertices_m = {{0, 0}, {1, 0}, {0, 1}};
  spec.resolution_m = 0.0;
  EXPECT_NE(ValidateMapSpec(spec).message().find("resolution_m"), std::string::npos);
  spec.resolution_m = 0.1;
  spec.band = ElevationBand{1.0, -1.0};
  EXPECT_NE(ValidateMapSpec(spec).message().find("band"), std::string::npos);
  spec.band.reset();
  EXPECT_TRUE(ValidateMapSpec(spec).ok());
}

}  // namespace
}  // namespace locus::core
