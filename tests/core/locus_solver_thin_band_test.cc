// A band however thin, however far above the frames' points, costs a map
// no more than its samples and labels nothing it cannot see. The search
// starts below a band's top where a frame has nothing above, a number of
// steps worked out as (band top - the frame's free height) / step: for a
// band 2e-30 m thick above the points that is about 1e28 steps, which once
// overflowed its int (undefined behaviour; the map fuzzer found it through
// a request's band). This test's file is built with UBSan's
// float-cast-overflow check, fatal (tests/core/CMakeLists.txt).

#include <vector>

#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "gtest/gtest.h"
#include "tests/core/analytic_plane_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::core {
namespace {

using ::locus::testing::AnalyticPlane;
using ::locus::testing::IsOk;
using ::locus::testing::RenderPlaneFrame;

TEST(LocusSolverThinBand, ABandFarThinnerThanAStepAboveThePointsLabelsNothing) {
  const AnalyticPlane plane{/*height_m=*/-1.0};
  std::vector<PreprocessedFrame> frames;
  for (int i = 0; i < 2; ++i) {
    absl::StatusOr<PreprocessedFrame> frame =
        PreprocessFrame(RenderPlaneFrame(plane, {0.4 * i, 0.0}, 0.0, i + 1));
    ASSERT_THAT(frame, IsOk());
    frames.push_back(*std::move(frame));
  }
  const std::vector<const PreprocessedFrame*> newest_first = {&frames[1], &frames[0]};
  for (const MapPolicy policy : {MapPolicy::kNewest, MapPolicy::kFused}) {
    MapSpec spec;
    spec.polygon = Polygon2{{{3.0, -1.0}, {5.0, -1.0}, {5.0, 1.0}, {3.0, 1.0}}};
    spec.resolution_m = 0.05;
    spec.policy = policy;
    spec.band = ElevationBand{-1e-30, 1e-30};  // valid: min < max, and 1 m above the plane
    ASSERT_TRUE(ValidateMapSpec(spec).ok());
    const absl::StatusOr<ElevationMap> map = LocusSolver().Solve(spec, newest_first);
    ASSERT_THAT(map, IsOk());
    // Nothing of the plane lies in the band, and free space is no surface.
    EXPECT_EQ(map->stats.cells_known, 0);
    EXPECT_EQ(map->stats.cells_occluded, 0);
    EXPECT_EQ(map->stats.cells_unknown, static_cast<int64_t>(map->grid.size()));
  }
  // The same band well under the points is hidden by the plane: OCCLUDED
  // or UNKNOWN, never KNOWN.
  MapSpec below;
  below.polygon = Polygon2{{{3.0, -1.0}, {5.0, -1.0}, {5.0, 1.0}, {3.0, 1.0}}};
  below.resolution_m = 0.05;
  below.band = ElevationBand{-2.0 - 1e-15, -2.0 + 1e-15};
  const absl::StatusOr<ElevationMap> hidden = LocusSolver().Solve(below, newest_first);
  ASSERT_THAT(hidden, IsOk());
  EXPECT_EQ(hidden->stats.cells_known, 0);
}

}  // namespace
}  // namespace locus::core
