// The elevation_mapping baseline (core/baseline): every valid pixel lands in
// its cell with a Kalman height update; a measurement far above a cell
// resets it, one far below is ignored; cells no pixel reached are UNKNOWN
// and nothing is OCCLUDED.

#include "core/baseline/height_map_fusion.h"

#include <cmath>
#include <vector>

#include "core/preprocessed_frame.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "tests/support/status_matchers.h"

namespace locus::baseline {
namespace {

using ::locus::testing::IsOk;

core::PreprocessedFrame FrameOverPlane(double height_m, double noise_sigma_m, uint64_t frame_id) {
  const sim::HeightField plane =
      sim::MakePlane(height_m, Eigen::Vector2d(-5.0, -8.0), Eigen::Vector2d(15.0, 8.0), 0.05);
  sim::ScannerSimOptions options;
  options.range_noise_sigma_m = noise_sigma_m;
  const sim::ScannerSimulator scanner(plane, options, 3);
  core::RobotState robot;
  robot.body_in_world = core::PoseFromTranslationRpy(Eigen::Vector3d(0.0, 0.0, 2.0), 0, 0, 0);
  absl::StatusOr<core::PreprocessedFrame> frame = core::PreprocessFrame(
      scanner.Acquire(robot, sim::DefaultSensorInBody(), "test", frame_id, 1));
  EXPECT_THAT(frame, IsOk());
  return *std::move(frame);
}

// 2 m x 2 m at 5 cm, 3-5 m ahead of the body (in view); and the same
// behind the body (out of view).
core::MapSpec AheadSpec() {
  core::MapSpec spec;
  spec.polygon.vertices_m = {{3.0, -1.0}, {5.0, -1.0}, {5.0, 1.0}, {3.0, 1.0}};
  spec.resolution_m = 0.05;
  return spec;
}

TEST(HeightMapFusion, CellsInViewGetThePlaneHeightAndNothingIsOccluded) {
  const core::PreprocessedFrame frame = FrameOverPlane(0.3, 0.0, 1);
  const std::vector<const core::PreprocessedFrame*> frames = {&frame};
  absl::StatusOr<core::ElevationMap> map = FuseHeightMap(AheadSpec(), frames);
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->stats.cells_occluded, 0);
  EXPECT_GT(map->stats.cells_known, 0.9 * map->grid.size());
  for (std::size_t i = 0; i < map->grid.size(); ++i) {
    if (map->LabelAt(i) == core::CellLabel::kKnown) {
      EXPECT_NEAR(map->elevation_m[i], 0.3, 0.01);
    }
  }
}

TEST(HeightMapFusion, CellsNoPixelReachedAreUnknown) {
  const core::PreprocessedFrame frame = FrameOverPlane(0.0, 0.0, 1);
  const std::vector<const core::PreprocessedFrame*> frames = {&frame};
  core::MapSpec behind = AheadSpec();
  behind.polygon.vertices_m = {{-3.0, -1.0}, {-1.0, -1.0}, {-1.0, 1.0}, {-3.0, 1.0}};
  absl::StatusOr<core::ElevationMap> map = FuseHeightMap(behind, frames);
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->stats.cells_known, 0);
  EXPECT_EQ(map->stats.cells_unknown, static_cast<int64_t>(map->grid.size()));
}

TEST(HeightMapFusion, MeasurementFarAboveResetsAndFarBelowIsIgnored) {
  const core::PreprocessedFrame low = FrameOverPlane(0.0, 0.0, 1);
  const core::PreprocessedFrame high = FrameOverPlane(0.5, 0.0, 2);
  // Oldest first is the update order; either way the higher surface stays.
  for (const auto& newest_first : {std::vector<const core::PreprocessedFrame*>{&high, &low},
                                   std::vector<const core::PreprocessedFrame*>{&low, &high}}) {
    absl::StatusOr<core::ElevationMap> map = FuseHeightMap(AheadSpec(), newest_first);
    ASSERT_THAT(map, IsOk());
    int64_t known = 0;
    for (std::size_t i = 0; i < map->grid.size(); ++i) {
      if (map->LabelAt(i) != core::CellLabel::kKnown) continue;
      ++known;
      EXPECT_NEAR(map->elevation_m[i], 0.5, 0.01);
    }
    EXPECT_GT(known, 0);
  }
}

TEST(HeightMapFusion, FusingMoreFramesShrinksTheStddev) {
  std::vector<core::PreprocessedFrame> frames;
  for (uint64_t id = 1; id <= 5; ++id) frames.push_back(FrameOverPlane(0.0, 0.10, id));
  const std::vector<const core::PreprocessedFrame*> one = {&frames[0]};
  std::vector<const core::PreprocessedFrame*> all;
  for (const core::PreprocessedFrame& frame : frames) all.push_back(&frame);
  absl::StatusOr<core::ElevationMap> single = FuseHeightMap(AheadSpec(), one);
  absl::StatusOr<core::ElevationMap> fused = FuseHeightMap(AheadSpec(), all);
  ASSERT_THAT(single, IsOk());
  ASSERT_THAT(fused, IsOk());
  double sum_single = 0.0, sum_fused = 0.0;
  int64_t n = 0;
  for (std::size_t i = 0; i < single->grid.size(); ++i) {
    if (single->LabelAt(i) != core::CellLabel::kKnown ||
        fused->LabelAt(i) != core::CellLabel::kKnown) {
      continue;
    }
    sum_single += single->stddev_m[i];
    sum_fused += fused->stddev_m[i];
    ++n;
  }
  ASSERT_GT(n, 0);
  EXPECT_LT(sum_fused, 0.8 * sum_single);
}

}  // namespace
}  // namespace locus::baseline
