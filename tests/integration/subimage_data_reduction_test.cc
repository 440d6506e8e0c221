// The data reduction of subimaging (paper section 4.2, Table 1) on a
// simulated walk over the obstacle course: 1 m^2 foothold queries ahead of
// the robot, through the real server (in-process, in-memory store) and the
// real client, as elevation maps at 2.5 cm (the frames' subimages used
// in-process) and as GetSubimages calls. The paper reports that subimaging
// cuts the image data moved by 75-90%; the figures are printed, and the
// reduction must be at least the paper's 75%.

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "proto/conversions.h"
#include "sensor_bridge/sim/walk.h"
#include "server/locus_server.h"
#include "server/subimage_query.h"
#include "tests/server/server_test_util.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;

constexpr int kSteps = 10;

struct Reduction {
  uint64_t subimages = 0;
  uint64_t bytes_saved = 0;
  uint64_t full_bytes = 0;  // what the same frames would have cost whole
  double fraction() const { return full_bytes == 0 ? 0.0 : double(bytes_saved) / full_bytes; }
};

Reduction Delta(const v1::Stats& before, const v1::Stats& after, uint64_t full_image_bytes) {
  Reduction r;
  r.subimages = after.subimages_transferred() - before.subimages_transferred();
  r.bytes_saved = after.bytes_saved_by_subimaging() - before.bytes_saved_by_subimaging();
  r.full_bytes = r.subimages * full_image_bytes;
  return r;
}

TEST(SubimageDataReduction, FootholdQueriesOnASimulatedWalkMoveAQuarterOfTheImageDataOrLess) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 3);
  std::vector<v1::Frame> frames;
  core::ScannerModel scanner;
  for (int i = 0; i < kSteps; ++i) {
    const core::RangeFrame frame = walk.NextFrame();
    scanner = frame.scanner;
    proto::FrameToProto(frame, &frames.emplace_back());
  }
  const uint64_t full_image_bytes =
      static_cast<uint64_t>(scanner.rows) * scanner.cols * server::kSubimageBytesPerPixel;

  server::ServerOptions options;
  options.listen_address = "";
  options.store_spec = "memory";
  absl::StatusOr<std::unique_ptr<server::LocusServer>> server = server::LocusServer::Start(options);
  ASSERT_THAT(server, IsOk());
  auto stub = v1::TerrainMapService::NewStub((*server)->InProcessChannel());
  server::testing::StreamResult streamed = server::testing::StreamAll(*stub, frames);
  ASSERT_TRUE(streamed.status.ok()) << streamed.status.error_message();
  client::TerrainMapClient client((*server)->InProcessChannel());

  // Foothold squares 1 m x 1 m on the ground the walk saw: 2 m to 7 m ahead
  // of the last body pose, 2 m either side of the path.
  const Eigen::Vector3d body = walk.robot().body_in_world.translation();
  std::vector<core::Polygon2> footholds;
  for (double dx = 2.0; dx <= 6.0; dx += 1.0) {
    for (double y = -2.0; y <= 1.0; y += 1.0) {
      const double x = body.x() + dx;
      footholds.push_back(core::Polygon2{{{x, y}, {x + 1, y}, {x + 1, y + 1}, {x, y + 1}}});
    }
  }

  // Maps: the Local Terrain Mapper's subimages, in-process, default band.
  const v1::Stats before_maps = client.GetStats().value();
  int images_examined = 0;
  for (const core::Polygon2& foothold : footholds) {
    v1::MapRequest request;
    for (const Eigen::Vector2d& v : foothold.vertices_m) {
      v1::Point2* p = request.add_polygon();
      p->set_x_m(v.x());
      p->set_y_m(v.y());
    }
    request.set_resolution_m(0.025);
    request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
    auto map = client.GetElevationMap(request, absl::Seconds(60));
    ASSERT_THAT(map, IsOk());
    images_examined += map->map.stats.images_examined;
    EXPECT_GT(map->map.stats.cells_known, 0)
        << "foothold at " << foothold.vertices_m[0].transpose();
  }
  const v1::Stats after_maps = client.GetStats().value();
  const Reduction maps = Delta(before_maps, after_maps, full_image_bytes);
  EXPECT_EQ(maps.subimages, static_cast<uint64_t>(images_examined));

  // GetSubimages: the planner's band, the truth's heights over the square
  // widened by 0.25 m.
  Reduction streamed_reduction;
  for (const core::Polygon2& foothold : footholds) {
    double lo = 1e9, hi = -1e9;
    const auto [min_xy, max_xy] = core::PolygonBounds(foothold);
    for (double x = min_xy.x(); x <= max_xy.x(); x += 0.05) {
      for (double y = min_xy.y(); y <= max_xy.y(); y += 0.05) {
        lo = std::min(lo, walk.terrain().HeightAt(x, y));
        hi = std::max(hi, walk.terrain().HeightAt(x, y));
      }
    }
    v1::SubimageRequest request;
    for (const Eigen::Vector2d& v : foothold.vertices_m) {
      v1::Point2* p = request.add_polygon_world();
      p->set_x_m(v.x());
      p->set_y_m(v.y());
    }
    request.mutable_band()->set_min_m(lo - 0.25);
    request.mutable_band()->set_max_m(hi + 0.25);
    const v1::Stats before = client.GetStats().value();
    auto subimages = client.GetSubimages(request, absl::Seconds(60));
    ASSERT_THAT(subimages, IsOk());
    EXPECT_FALSE(subimages->empty());
    const Reduction one = Delta(before, client.GetStats().value(), full_image_bytes);
    EXPECT_EQ(one.subimages, subimages->size());
    uint64_t bytes_received = 0;
    for (const core::Subimage& s : *subimages) {
      bytes_received +=
          static_cast<uint64_t>(s.rect.pixel_count()) * server::kSubimageBytesPerPixel;
    }
    EXPECT_EQ(bytes_received + one.bytes_saved, one.full_bytes);
    streamed_reduction.subimages += one.subimages;
    streamed_reduction.bytes_saved += one.bytes_saved;
    streamed_reduction.full_bytes += one.full_bytes;
  }

  std::printf(
      "%zu foothold queries (1 m^2) over a %d-frame obstacle-course walk:\n"
      "  maps at 2.5 cm (in-process, default band): %llu subimages, %.1f%% of the image bytes "
      "saved (%.2f MB of %.2f MB)\n"
      "  GetSubimages (band = ground +- 0.25 m): %llu subimages, %.1f%% of the image bytes saved "
      "(%.2f MB of %.2f MB)\n",
      footholds.size(), kSteps, static_cast<unsigned long long>(maps.subimages),
      100.0 * maps.fraction(), maps.bytes_saved / 1e6, maps.full_bytes / 1e6,
      static_cast<unsigned long long>(streamed_reduction.subimages),
      100.0 * streamed_reduction.fraction(), streamed_reduction.bytes_saved / 1e6,
      streamed_reduction.full_bytes / 1e6);

  // The paper: 75-90%. A 1 m^2 patch is a small part of a 60 x 60 degree
  // view, so at least the paper's lower figure must hold; and each query
  // still moves some pixels.
  EXPECT_GT(maps.subimages, footholds.size());
  EXPECT_GE(maps.fraction(), 0.75);
  EXPECT_LT(maps.fraction(), 0.999);
  EXPECT_GE(streamed_reduction.fraction(), 0.75);
  EXPECT_LT(streamed_reduction.fraction(), 0.999);
}

}  // namespace
}  // namespace locus
