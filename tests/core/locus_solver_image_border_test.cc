// The solver searches a cell's line only where it may land in the image
// (worked out per line from the field of view): a patch larger than the
// frame's footprint, in the world frame and in a tilted one, still has every
// cell whose surface point images a pixel inside the border KNOWN, at its
// height, right up to the border.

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

struct BorderCase {
  const char* name;
  Pose3 map_in_world;
};

class LocusSolverImageBorder : public ::testing::TestWithParam<BorderCase> {};

TEST_P(LocusSolverImageBorder, CellsImagedAPixelInsideTheBorderAreKnown) {
  const BorderCase& param = GetParam();
  const AnalyticPlane plane{0.2, 0.1, 0.5};
  // 64-pixel images: a coarse step, so that a line cut short by a sample
  // would lose cells along the whole border.
  auto frame = PreprocessFrame(RenderPlaneFrame(plane, {0.0, 0.0}, 0.0, 1, 64));
  ASSERT_THAT(frame, IsOk());
  // The footprint spans about x in [1, 8] m, |y| < 5 m: the patch overlaps
  // it on every side.
  MapSpec spec;
  spec.polygon = Polygon2{{{-1.0, -7.0}, {10.0, -7.0}, {10.0, 7.0}, {-1.0, 7.0}}};
  spec.resolution_m = 0.05;
  spec.map_in_world = param.map_in_world;
  const PreprocessedFrame* frames[] = {&*frame};
  auto map = LocusSolver().Solve(spec, frames);
  ASSERT_THAT(map, IsOk());

  // The plane as n . p = d (world frame).
  const double t = std::tan(plane.slope_rad);
  const Eigen::Vector3d normal(-t * std::cos(plane.uphill_azimuth_rad),
                               -t * std::sin(plane.uphill_azimuth_rad), 1.0);
  const Eigen::Vector3d up = spec.map_in_world.linear().col(2);
  const ScannerModel& scanner = frame->frame.scanner;
  int64_t inside_border = 0, known = 0, border_rows_or_cols = 0;
  double worst_m = 0.0;
  for (int r = 0; r < map->grid.rows; ++r) {
    for (int c = 0; c < map->grid.cols; ++c) {
      const Eigen::Vector2d xy = map->grid.CellCenter(r, c);
      const Eigen::Vector3d base = spec.map_in_world * Eigen::Vector3d(xy.x(), xy.y(), 0.0);
      const double height_m = (plane.height_m - normal.dot(base)) / normal.dot(up);
      const auto pixel = scanner.Project(frame->world_in_sensor * (base + height_m * up));
      if (!pixel || !(pixel->row >= 1 && pixel->col >= 1 && pixel->row <= scanner.rows - 2 &&
                      pixel->col <= scanner.cols - 2)) {
        continue;
      }
      // ...in quads the preprocessing kept, with their neighbours (the
      // samples around the crossing may fall in those).
      bool interpolable = true;
      for (int qr = static_cast<int>(pixel->row) - 1; qr <= static_cast<int>(pixel->row) + 1;
           ++qr) {
        for (int qc = static_cast<int>(pixel->col) - 1; qc <= static_cast<int>(pixel->col) + 1;
             ++qc) {
          interpolable = interpolable && qr >= 0 && qc >= 0 && qr < frame->quad_ok.rows &&
                         qc < frame->quad_ok.cols && frame->quad_ok(qr, qc) != 0;
        }
      }
      if (!interpolable) continue;
      ++inside_border;
      border_rows_or_cols += pixel->row < 2 || pixel->col < 2 || pixel->row > scanner.rows - 3 ||
                             pixel->col > scanner.cols - 3;
      const std::size_t i = map->grid.Index(r, c);
      if (map->LabelAt(i) != CellLabel::kKnown) {
        ADD_FAILURE() << param.name << ": cell (" << r << ", " << c << ") imaged at pixel ("
                      << pixel->row << ", " << pixel->col << ") is not KNOWN";
        continue;
      }
      ++known;
      worst_m = std::max(worst_m, std::abs(map->elevation_m[i] - height_m));
    }
  }
  EXPECT_GE(inside_border, 5'000) << param.name;
  EXPECT_GE(border_rows_or_cols, 100) << param.name;  // the border is in the test
  EXPECT_EQ(known, inside_border) << param.name;
  EXPECT_LE(worst_m, 0.01) << param.name;
}

INSTANTIATE_TEST_SUITE_P(
    Frames, LocusSolverImageBorder,
    ::testing::Values(BorderCase{"world", Pose3::Identity()},
                      BorderCase{"tilted", PoseFromTranslationRpy(Eigen::Vector3d(0.5, 0.0, 0.3),
                                                                  0.25, -0.2, 0.1)}),
    [](const ::testing::TestParamInfo<BorderCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace locus::core
