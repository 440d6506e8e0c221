// What it would cost a map on a PostgreSQL replica to take its candidate
// frames from the database (FrameStore::ListOver: the indexed ST_Intersects
// on the footprint's GiST index) instead of the replica's footprint index in
// memory (server/footprint_index.h, fed by LISTEN/NOTIFY): N real frames
// (ranges 1.2-3.2 m), spread on a grid of walks 1 m apart, 0.5 m between
// frames, stored in a database of its own
// cluster and indexed in memory; then the candidates of a foothold's square
// (0.3 m, a leg's next step) asked K times of each. Prints ms per query
// (median and 90th percentile) and the candidates each found (they need not
// agree: the database tests the box of the valid points, the index the
// frame's ground footprint, which holds the rays from the sensor too).
//
//   build/tests/bench/locus_postgres_list_over_bench [N ...]   (default 1000 10000)

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/preprocessed_frame.h"
#include "server/footprint_index.h"
#include "storage/frame_store.h"
#include "tests/proto/test_frames.h"
#include "tests/support/test_postgres.h"

namespace {

constexpr int kQueries = 200;
constexpr double kFootholdM = 0.3;

struct Timing {
  double median_ms = 0;
  double p90_ms = 0;
  std::size_t candidates = 0;
};

template <typename Query>
Timing Time(Query&& query) {
  std::vector<double> ms;
  Timing timing;
  for (int i = 0; i < kQueries; ++i) {
    const auto start = std::chrono::steady_clock::now();
    timing.candidates = query();
    const std::chrono::duration<double, std::milli> took = std::chrono::steady_clock::now() - start;
    ms.push_back(took.count());
  }
  std::sort(ms.begin(), ms.end());
  timing.median_ms = ms[ms.size() / 2];
  timing.p90_ms = ms[ms.size() * 9 / 10];
  return timing;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {1000, 10000};
  if (argc > 1) {
    sizes.clear();
    for (int i = 1; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  }
  auto cluster = locus::testing::TestPostgres::StartOwn();
  if (!cluster.ok()) {
    std::fprintf(stderr, "%s\n", cluster.status().ToString().c_str());
    return 1;
  }
  for (const int n : sizes) {
    auto database = (*cluster)->NewDatabase();
    if (!database.ok()) return 1;
    auto store = locus::storage::OpenFrameStore("postgres:" + (*database)->uri());
    if (!store.ok()) return 1;
    locus::server::FootprintIndex index;
    Eigen::Vector2d middle = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) {
      locus::core::RangeFrame raw = locus::testing::MakeTestFrame("b", i, 1000 + i, 24, 40, i);
      // Ranges of 1.2-3.2 m (the test frame's span 0.25-40 m): footprints a
      // few metres across, as a walking robot's scanner sees the ground.
      for (uint16_t& counts : raw.range_counts) counts = 100 + counts % 200;
      // Walks along x, 1 m apart along y, 100 frames (0.5 m apart) each.
      const Eigen::Vector3d shift(0.5 * (i % 100), 1.0 * (i / 100), 0.0);
      raw.robot.body_in_world.translation() += shift;
      raw.sensor_in_world = raw.robot.body_in_world * raw.sensor_in_body;
      auto frame = locus::core::PreprocessFrame(raw);
      if (!frame.ok() || !(*store)->Put(*frame).ok()) return 1;
      auto geometry =
          std::make_shared<const locus::server::FrameGeometry>(locus::server::GeometryOf(*frame));
      if (i == n / 2)
        middle = 0.5 * (geometry->points_min_world_m + geometry->points_max_world_m).head<2>();
      index.Insert(std::move(geometry));
    }
    locus::core::Polygon2 foothold;
    const double h = 0.5 * kFootholdM;
    foothold.vertices_m = {middle + Eigen::Vector2d(-h, -h), middle + Eigen::Vector2d(h, -h),
                           middle + Eigen::Vector2d(h, h), middle + Eigen::Vector2d(-h, h)};
    const Timing database_timing = Time([&] {
      auto listed = (*store)->ListOver(foothold);
      return listed.ok() ? listed->size() : 0;
    });
    const Timing memory_timing = Time([&] { return index.FramesOver(foothold, "").size(); });
    std::printf(
        "%d frames: ListOver %.3f ms median, %.3f ms p90 (%zu candidates); footprint index "
        "%.4f ms median, %.4f ms p90 (%zu candidates)\n",
        n, database_timing.median_ms, database_timing.p90_ms, database_timing.candidates,
        memory_timing.median_ms, memory_timing.p90_ms, memory_timing.candidates);
  }
  return 0;
}
