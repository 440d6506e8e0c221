// The subimage query's cost: the rectangle of a 1 m^2 foothold prism in one
// 256 x 256 frame (geometry only), and the Image Queue Manager's query over
// the frames of a 40-frame obstacle-course walk (footprint index, then a
// rectangle per candidate; and with the kept frames' pixels from the cache).

#include <memory>
#include <vector>

#include "benchmark/benchmark.h"
#include "core/subimage.h"
#include "sensor_bridge/sim/walk.h"
#include "server/image_queue.h"
#include "storage/frame_store.h"

namespace locus {
namespace {

constexpr int kFrames = 40;

server::ImageQueue& Queue() {
  static server::ImageQueue* queue = [] {
    sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 5);
    auto created = server::ImageQueue::Create(storage::OpenFrameStore("memory").value());
    for (int i = 0; i < kFrames; ++i) (void)(*created)->Ingest(walk.NextFrame());
    return created->release();
  }();
  return *queue;
}

// 1 m x 1 m, 3 m ahead of the newest body pose (facing +x), ground +- 0.5 m.
core::RegionPrism Foothold() {
  const server::FrameInfo newest = Queue().Infos("", 1).front();
  const Eigen::Vector3d body = newest.robot.body_in_world.translation();
  const double x0 = body.x() + 2.5, y0 = body.y() - 0.5, ground = body.z() - 2.0;
  return core::RegionPrism{
      core::Polygon2{{{x0, y0}, {x0 + 1.0, y0}, {x0 + 1.0, y0 + 1.0}, {x0, y0 + 1.0}}},
      core::ElevationBand{ground - 0.5, ground + 0.5}};
}

// The IQM's query for that prism, over every source and frame.
server::SubimageQuery FootholdQuery() {
  const core::RegionPrism prism = Foothold();
  server::SubimageQuery query;
  query.polygon = prism.polygon;
  query.band = prism.band;
  return query;
}

void BM_SubimageRectOneFrame(benchmark::State& state) {
  const server::FrameInfo newest = Queue().Infos("", 1).front();
  const core::RegionPrism prism = Foothold();
  core::PixelRect rect;
  for (auto _ : state) {
    rect = core::SubimageRect(newest.scanner, newest.sensor_in_world, prism);
    benchmark::DoNotOptimize(rect);
  }
  state.counters["rect_pixels"] = static_cast<double>(rect.pixel_count());
}
BENCHMARK(BM_SubimageRectOneFrame);

void BM_SelectSubimages(benchmark::State& state) {
  const server::SubimageQuery query = FootholdQuery();
  std::size_t seen = 0;
  for (auto _ : state) {
    seen = Queue().SelectSubimages(query).frames.size();
    benchmark::DoNotOptimize(seen);
  }
  state.counters["frames_stored"] = kFrames;
  state.counters["frames_seeing"] = static_cast<double>(seen);
}
BENCHMARK(BM_SelectSubimages);

void BM_SelectAndLoadSubimagesWithCachedPixels(benchmark::State& state) {
  const server::SubimageQuery query = FootholdQuery();
  for (auto _ : state) {
    benchmark::DoNotOptimize(Queue().LoadSubimages(Queue().SelectSubimages(query).frames));
  }
}
BENCHMARK(BM_SelectAndLoadSubimagesWithCachedPixels);

}  // namespace
}  // namespace locus

BENCHMARK_MAIN();
