// Any robot through the real locus-server process: a wheeled robot's frame
// (no legs) and a quadruped's (four legs, each with its own geometry) are
// stored and mapped. The quadruped's legs stand in the scanner's view and
// the simulator draws them; the server masks them with the geometry the
// frame carries (no --leg_geometry), so its map keeps to the ground, where
// the same frame without leg geometry maps the legs as terrain.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/frame_uploader.h"
#include "client/terrain_map_client.h"
#include "core/range_frame.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;

constexpr uint64_t kSeed = 3;
constexpr double kBodyHeightM = 2.0;
constexpr double kLegRadiusM = 0.1;

// The quadruped's legs: hips at the body's front and rear corners; the
// front feet stand 1.6 m ahead, in the scanner's view.
std::vector<core::LegState> QuadrupedLegs(const sim::HeightField& terrain,
                                          const core::Pose3& body_in_world) {
  struct Corner {
    Eigen::Vector3d hip, foot_xy;
  };
  const Corner corners[4] = {{{1.2, 0.4, 0.0}, {1.6, 0.4, 0.0}},
                             {{1.2, -0.4, 0.0}, {1.6, -0.4, 0.0}},
                             {{-1.2, 0.4, 0.0}, {-1.6, 0.4, 0.0}},
                             {{-1.2, -0.4, 0.0}, {-1.6, -0.4, 0.0}}};
  std::vector<core::LegState> legs;
  for (const Corner& corner : corners) {
    const Eigen::Vector3d foot_world = body_in_world * corner.foot_xy;
    const double ground = terrain.HeightAt(foot_world.x(), foot_world.y());
    Eigen::Vector3d foot = corner.foot_xy;
    foot.z() = ground - body_in_world.translation().z();
    legs.push_back({.foot_in_body_m = foot,
                    .in_contact = true,
                    .hip_in_body_m = corner.hip,
                    .radius_m = kLegRadiusM});
  }
  return legs;
}

v1::MapRequest GroundAhead(const std::string& source_id) {
  v1::MapRequest request;
  for (auto [x, y] : {std::pair{0.8, -1.5}, {4.0, -1.5}, {4.0, 1.5}, {0.8, 1.5}}) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(x);
    p->set_y_m(y);
  }
  request.set_resolution_m(0.05);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  request.set_source_id(source_id);
  return request;
}

// KNOWN cells and the largest height of a KNOWN cell above the terrain.
struct MapVsGround {
  int64_t known = 0;
  double max_above_m = -std::numeric_limits<double>::infinity();
};

MapVsGround Compare(const core::ElevationMap& map, const sim::HeightField& terrain) {
  MapVsGround out;
  for (int r = 0; r < map.grid.rows; ++r) {
    for (int c = 0; c < map.grid.cols; ++c) {
      const std::size_t i = map.grid.Index(r, c);
      if (map.LabelAt(i) != core::CellLabel::kKnown) continue;
      const Eigen::Vector2d xy = map.grid.CellCenter(r, c);
      ++out.known;
      out.max_above_m =
          std::max(out.max_above_m, map.elevation_m[i] - terrain.HeightAt(xy.x(), xy.y()));
    }
  }
  return out;
}

class AnyRobot : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/programs.log";
  }
  void TearDown() override { testing::KeepForALookIfFailed(dir_, log_, HasFailure()); }

  std::string dir_;
  std::string log_;
};

TEST_F(AnyRobot, FramesWithNoLegsAndWithFourLegsAreStoredAndMapped) {
  absl::StatusOr<testing::ServerProcess> server =
      testing::ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + dir_ + "/store", dir_, log_);
  ASSERT_THAT(server, IsOk());
  absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
      client::TerrainMapClient::Connect(server->address());
  ASSERT_THAT(client, IsOk());
  ASSERT_THAT((*client)->WaitForReady(absl::Seconds(10)), IsOk());

  const sim::HeightField terrain = sim::MakeScenarioTerrain(sim::Scenario::kField, kSeed);
  sim::ScannerSimOptions options;
  options.artefacts.legs.enabled = true;  // the scanner sees the legs it is given
  options.artefacts.legs.geometry.radius_m = kLegRadiusM;
  const core::Pose3 body = core::PoseFromTranslationRpy(
      {0.0, 0.0, terrain.HeightAt(0.0, 0.0) + kBodyHeightM}, 0.0, 0.0, 0.0);
  core::RobotState quadruped;
  quadruped.body_in_world = body;
  quadruped.legs = QuadrupedLegs(terrain, body);
  options.artefacts.legs.geometry.hip_in_body_m.clear();  // not the hexapod's
  for (const core::LegState& leg : quadruped.legs) {
    options.artefacts.legs.geometry.hip_in_body_m.push_back(leg.hip_in_body_m);
  }
  const sim::ScannerSimulator scanner(terrain, options, kSeed);

  core::RobotState wheeled;  // no legs
  wheeled.body_in_world = body;
  core::RobotState unmasked = quadruped;  // the same legs, no geometry
  for (core::LegState& leg : unmasked.legs) leg.radius_m = 0.0;
  const int64_t now_ns = absl::ToUnixNanos(absl::Now());
  const std::vector<std::pair<std::string, const core::RobotState*>> robots = {
      {"wheeled", &wheeled}, {"quadruped", &quadruped}, {"quadruped-unmasked", &unmasked}};
  absl::StatusOr<std::unique_ptr<client::FrameUploader>> uploader =
      client::FrameUploader::Open(**client);
  ASSERT_THAT(uploader, IsOk());
  for (const auto& [source, robot] : robots) {
    const core::RangeFrame frame =
        scanner.Acquire(*robot, sim::DefaultSensorInBody(), source, 1, now_ns);
    const absl::StatusOr<v1::FrameAck> ack = (*uploader)->SendAndWait(frame);
    ASSERT_THAT(ack, IsOk()) << source;
    EXPECT_FALSE(ack->duplicate()) << source;
  }
  ASSERT_THAT((*uploader)->Close(), IsOk());

  std::map<std::string, MapVsGround> seen;
  for (const auto& [source, robot] : robots) {
    const absl::StatusOr<client::ElevationMapReply> map =
        (*client)->GetElevationMap(GroundAhead(source), absl::Seconds(60));
    ASSERT_THAT(map, IsOk()) << source;
    seen[source] = Compare(map->map, terrain);
    std::printf("%s (%zu legs): %ld KNOWN cells, at most %.3f m above the ground\n", source.c_str(),
                robot->legs.size(), static_cast<long>(seen[source].known),
                seen[source].max_above_m);
    EXPECT_GT(seen[source].known, 1000) << source;
  }
  // Noise-free ground maps within a few centimetres; a leg mapped as terrain
  // stands far above it.
  EXPECT_LT(seen["wheeled"].max_above_m, 0.15);
  EXPECT_LT(seen["quadruped"].max_above_m, 0.15);
  EXPECT_GT(seen["quadruped-unmasked"].max_above_m, 0.5);
  EXPECT_LT(seen["quadruped"].known, seen["wheeled"].known);  // the legs hide some ground
  EXPECT_EQ(server->Stop().value_or(-1), 0);
}

}  // namespace
}  // namespace locus
