// A map job passes over, without reading them, the older frames that can say
// nothing of the cells its newer batches left open (MapBudget::
// pass_over_settled, internal::MaySayAnythingOf). The property: over
// generated terrain walked again and again, every foothold map at the places
// a planner asks for (the seen region, its edges included, where some cells
// never settle) is bit for bit the map built reading every frame up to the
// cap, under both policies (labels, elevations, stddevs, bounds and the
// frames used); and the pre-filter does pass frames over there, reading
// fewer frames in all (or the test would prove nothing).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/elevation_map.h"
#include "core/locus_solver.h"
#include "gtest/gtest.h"
#include "proto/conversions.h"
#include "sensor_bridge/sim/walk.h"
#include "server/image_queue.h"
#include "server/internal/map_job.h"
#include "server/map_budget.h"
#include "storage/frame_store.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;

constexpr int kFramesPerWalk = 20;

// The obstacle course walked three times (range noise 2 cm, none, 5 cm: one
// terrain, different frames), each walk later than the one before, under
// new frame ids.
std::unique_ptr<ImageQueue> WalkedThreeTimes() {
  auto created = ImageQueue::Create(storage::OpenFrameStore("memory").value());
  EXPECT_THAT(created, IsOk());
  std::unique_ptr<ImageQueue> queue = *std::move(created);
  const int64_t start_ns = absl::ToUnixNanos(absl::Now()) - int64_t{3600} * 1'000'000'000;
  uint64_t frame_id = 0;
  for (const double noise_m : {0.02, 0.0, 0.05}) {
    sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, noise_m, 5);
    for (int i = 0; i < kFramesPerWalk; ++i) {
      core::RangeFrame frame = walk.NextFrame();
      frame.frame_id = ++frame_id;
      frame.acquired_ns = start_ns + int64_t{500'000'000} * static_cast<int64_t>(frame_id);
      EXPECT_THAT(queue->Ingest(std::move(frame)), IsOk());
    }
  }
  return queue;
}

proto::ParsedMapRequest Square(const Eigen::Vector2d& centre, double half_m, double resolution_m,
                               v1::ReferenceFrame frame, v1::MapPolicy policy) {
  v1::MapRequest request;
  for (const auto& [dx, dy] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}}) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(centre.x() + dx * half_m);
    p->set_y_m(centre.y() + dy * half_m);
  }
  request.set_resolution_m(resolution_m);
  request.set_reference_frame(frame);
  request.set_policy(policy);
  absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(request);
  EXPECT_THAT(parsed, IsOk());
  return *parsed;
}

absl::StatusOr<internal::BuiltMap> Build(const proto::ParsedMapRequest& request,
                                         const ImageQueue& queue, bool pass_over) {
  MapBudget budget;
  budget.pass_over_settled = pass_over;
  core::LocusSolverOptions options;
  options.threads = 1;
  absl::StatusOr<internal::MapJob> job =
      internal::SelectMapJob(request, queue, options.band_margin_m, budget);
  if (!job.ok()) return job.status();
  return internal::BuildMap(*job, queue, options);
}

// Where locus-load asks for footholds: centres of KNOWN cells of a 30 m
// square around the newest body pose, 40 of them drawn with a fixed seed.
std::vector<Eigen::Vector2d> SeenCentres(const ImageQueue& queue) {
  absl::StatusOr<internal::BuiltMap> seen =
      Build(Square({0.0, 0.0}, 15.0, 0.25, v1::REFERENCE_FRAME_BODY_CURRENT, v1::MAP_POLICY_NEWEST),
            queue, true);
  EXPECT_THAT(seen, IsOk());
  std::vector<Eigen::Vector2d> known;
  const core::ElevationMap& map = seen->map;
  for (int r = 0; r < map.grid.rows; ++r) {
    for (int c = 0; c < map.grid.cols; ++c) {
      if (map.label[map.grid.Index(r, c)] != static_cast<uint8_t>(core::CellLabel::kKnown)) {
        continue;
      }
      const Eigen::Vector2d centre = map.grid.CellCenter(r, c);
      known.push_back((map.map_in_world * Eigen::Vector3d(centre.x(), centre.y(), 0.0)).head<2>());
    }
  }
  std::vector<Eigen::Vector2d> out;
  std::mt19937_64 random(11);
  for (int k = 0; k < 40 && !known.empty(); ++k) {
    out.push_back(known[std::uniform_int_distribution<std::size_t>(0, known.size() - 1)(random)]);
  }
  return out;
}

// Bit for bit (unset cells hold NaN, which == would call different).
bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(MapPassOverTest, FootholdMapsOverAWalkRepeatedAreTheMapsOfEveryFrameUpToTheCap) {
  std::unique_ptr<ImageQueue> queue = WalkedThreeTimes();
  ASSERT_EQ(queue->size(), static_cast<std::size_t>(3 * kFramesPerWalk));
  const std::vector<Eigen::Vector2d> centres = SeenCentres(*queue);
  ASSERT_FALSE(centres.empty());
  int passed_over = 0, read_filtered = 0, read_every = 0;
  for (const v1::MapPolicy policy : {v1::MAP_POLICY_NEWEST, v1::MAP_POLICY_FUSED}) {
    for (const Eigen::Vector2d& centre : centres) {
      SCOPED_TRACE(::testing::Message()
                   << v1::MapPolicy_Name(policy) << " at " << centre.x() << ", " << centre.y());
      const proto::ParsedMapRequest request =
          Square(centre, 0.5, 0.025, v1::REFERENCE_FRAME_WORLD, policy);
      absl::StatusOr<internal::BuiltMap> filtered = Build(request, *queue, true);
      absl::StatusOr<internal::BuiltMap> every = Build(request, *queue, false);
      ASSERT_THAT(filtered, IsOk());
      ASSERT_THAT(every, IsOk());
      EXPECT_EQ(every->passed_over, 0);
      EXPECT_EQ(filtered->map.label, every->map.label);
      EXPECT_TRUE(SameBits(filtered->map.elevation_m, every->map.elevation_m));
      EXPECT_TRUE(SameBits(filtered->map.stddev_m, every->map.stddev_m));
      EXPECT_TRUE(SameBits(filtered->map.upper_bound_m, every->map.upper_bound_m));
      EXPECT_EQ(filtered->map.stats.subimages_used, every->map.stats.subimages_used);
      // (A batch that passes frames over reaches further back than the
      // same batch reading them all, so one map may read a frame or two
      // beyond the other's last; the cells settled by then take none.)
      passed_over += filtered->passed_over;
      read_filtered += filtered->map.stats.images_examined;
      read_every += every->map.stats.images_examined;
    }
  }
  EXPECT_GT(passed_over, 0) << "no map passed a frame over: the property was not exercised";
  EXPECT_LT(read_filtered, read_every);
  std::printf("%zu maps: %d frames read, %d reading every frame; %d passed over\n",
              2 * centres.size(), read_filtered, read_every, passed_over);
}

// The x-y rectangle [lo, hi] as a world-frame map request at `resolution_m`.
proto::ParsedMapRequest Rectangle(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                  double resolution_m) {
  v1::MapRequest request;
  for (const Eigen::Vector2d& corner :
       {lo, Eigen::Vector2d(hi.x(), lo.y()), hi, Eigen::Vector2d(lo.x(), hi.y())}) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(corner.x());
    p->set_y_m(corner.y());
  }
  request.set_resolution_m(resolution_m);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  request.set_policy(v1::MAP_POLICY_NEWEST);
  absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(request);
  EXPECT_THAT(parsed, IsOk());
  return *parsed;
}

// Cells beyond every frame's valid points (beside the path walked, past
// the widest any frame saw) can never be placed, so they stay open to the
// end; but no frame can say anything of them (the solver rejects their
// lines in every frame), so they must cost no frame read. The property: a
// map over ground that straddles that edge reads exactly the frames the map
// of its near part alone reads, and their shared cells come out the same;
// reading every frame, it reads more.
TEST(MapPassOverTest, CellsBeyondEveryFramesPointsCostNoFrameRead) {
  std::unique_ptr<ImageQueue> queue = WalkedThreeTimes();
  SubimageQuery everything;
  everything.polygon.vertices_m = {{-500, -500}, {500, -500}, {500, 500}, {-500, 500}};
  const SubimageCandidates all = queue->SelectCandidates(everything);
  ASSERT_EQ(all.frames.size(), static_cast<std::size_t>(3 * kFramesPerWalk));
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const std::shared_ptr<const FrameGeometry>& frame : all.frames) {
    lo = lo.cwiseMin(frame->points_min_world_m.head<2>());
    hi = hi.cwiseMax(frame->points_max_world_m.head<2>());
  }
  // The widest seen ground on the left of the path: the KNOWN cell of
  // largest y on a coarse map of every frame's points.
  absl::StatusOr<internal::BuiltMap> coarse = Build(Rectangle(lo, hi, 0.25), *queue, true);
  ASSERT_THAT(coarse, IsOk());
  Eigen::Vector2d widest(0.0, -std::numeric_limits<double>::infinity());
  for (int r = 0; r < coarse->map.grid.rows; ++r) {
    for (int c = 0; c < coarse->map.grid.cols; ++c) {
      const Eigen::Vector2d centre = coarse->map.grid.CellCenter(r, c);
      if (coarse->map.LabelAt(coarse->map.grid.Index(r, c)) == core::CellLabel::kKnown &&
          centre.y() > widest.y()) {
        widest = centre;
      }
    }
  }
  ASSERT_TRUE(std::isfinite(widest.y())) << "nothing seen";
  constexpr double kResolutionM = 0.05;
  const auto on_edge = [&](double v) { return std::round(v / kResolutionM) * kResolutionM; };
  // The near part ends at the first cell edge beyond which every cell's
  // centre lies more than the solver's slack (a resolution) past every
  // frame's points; it holds every cell a frame can reach.
  const double split_y_m = (std::floor(hi.y() / kResolutionM + 0.5) + 1.0) * kResolutionM;
  const Eigen::Vector2d near_lo(on_edge(widest.x() - 1.0), on_edge(widest.y() - 1.0));
  const proto::ParsedMapRequest near =
      Rectangle(near_lo, {on_edge(widest.x() + 1.0), split_y_m}, kResolutionM);
  const proto::ParsedMapRequest straddling =
      Rectangle(near_lo, {on_edge(widest.x() + 1.0), split_y_m + 1.0}, kResolutionM);
  absl::StatusOr<internal::BuiltMap> near_map = Build(near, *queue, true);
  absl::StatusOr<internal::BuiltMap> straddling_map = Build(straddling, *queue, true);
  absl::StatusOr<internal::BuiltMap> straddling_every = Build(straddling, *queue, false);
  ASSERT_THAT(near_map, IsOk());
  ASSERT_THAT(straddling_map, IsOk());
  ASSERT_THAT(straddling_every, IsOk());
  ASSERT_GT(near_map->map.stats.cells_known, 0) << "the near part sees nothing: no edge here";
  EXPECT_EQ(straddling_map->map.stats.images_examined, near_map->map.stats.images_examined);
  EXPECT_GT(straddling_every->map.stats.images_examined, straddling_map->map.stats.images_examined);
  const core::GridGeometry& small = near_map->map.grid;
  const core::GridGeometry& large = straddling_map->map.grid;
  ASSERT_EQ(small.origin_m, large.origin_m);
  for (int r = 0; r < small.rows; ++r) {
    for (int c = 0; c < small.cols; ++c) {
      const std::size_t a = small.Index(r, c), b = large.Index(r, c);
      ASSERT_EQ(near_map->map.label[a], straddling_map->map.label[b]) << r << ", " << c;
      ASSERT_TRUE(SameBits({near_map->map.elevation_m[a]}, {straddling_map->map.elevation_m[b]}));
    }
  }
  std::printf(
      "points up to y = %.2f m, seen ground to %.2f m: %d frames read by the near part, "
      "%d by the straddling map, %d reading every frame\n",
      hi.y(), widest.y(), near_map->map.stats.images_examined,
      straddling_map->map.stats.images_examined, straddling_every->map.stats.images_examined);
}

}  // namespace
}  // namespace locus::server
