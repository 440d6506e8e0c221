#ifndef LOCUS_TESTS_INTEGRATION_PLANNER_SERVER_TEST_H_
#define LOCUS_TESTS_INTEGRATION_PLANNER_SERVER_TEST_H_

// What the foothold planner's tests against the real server share: the
// server, the simulated robot's body poses and feet, its frames, and the
// approach that shows the server the ground under the rear legs.

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "client/planner/leg_layout.h"
#include "client/terrain_map_client.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/integration/child_process.h"
#include "tests/support/status_matchers.h"

namespace locus::planner::testing {

inline constexpr double kDeg = std::numbers::pi / 180.0;
inline constexpr uint64_t kCourseSeed = 1;
inline constexpr int kApproachFrames = 6;  // nominal feet, before the planner takes over
inline constexpr double kApproachStartXM = -3.0;
inline constexpr double kStrideM = 0.5;
inline constexpr char kSourceId[] = "planner-walk";

// The robot: level, heading +x along y = path_y_m, its body origin
// body_height_m above the true ground under it (the simulator's walk,
// walk.h).
inline core::Pose3 BodyPoseAt(const sim::HeightField& terrain, double x_m, double path_y_m) {
  const double z = terrain.HeightAt(x_m, path_y_m) + sim::WalkOptions{}.body_height_m;
  return core::PoseFromTranslationRpy(Eigen::Vector3d(x_m, path_y_m, z), 0.0, 0.0, 0.0);
}

// Feet at their nominal places under `body`, on the true ground.
inline std::vector<Eigen::Vector3d> NominalFeet(const sim::HeightField& terrain,
                                                const core::Pose3& body,
                                                const std::vector<LegReach>& legs) {
  std::vector<Eigen::Vector3d> feet;
  for (const LegReach& leg : legs) {
    Eigen::Vector3d p = body * Eigen::Vector3d(leg.nominal_xy_m.x(), leg.nominal_xy_m.y(), 0.0);
    p.z() = terrain.HeightAt(p.x(), p.y());
    feet.push_back(p);
  }
  return feet;
}

// A real locus-server (child process, memory store) and a client with a
// frame uploader; frames of the simulated robot acquired and stored.
class PlannerServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = locus::testing::MakeTempDir();
    const std::string port_file = dir_ + "/port";
    auto server = ::locus::testing::ChildProcess::Start(
        LOCUS_SERVER_PATH,
        {"--listen", "127.0.0.1:0", "--store", "memory", "--port_file", port_file},
        dir_ + "/server.log");
    ASSERT_THAT(server, ::locus::testing::IsOk());
    server_.emplace(*std::move(server));
    auto port = locus::testing::WaitForPortFile(port_file, absl::Seconds(30));
    ASSERT_THAT(port, ::locus::testing::IsOk());
    address_ = absl::StrCat("127.0.0.1:", *port);
    auto client = client::TerrainMapClient::Connect(address_);
    ASSERT_THAT(client, ::locus::testing::IsOk());
    client_ = *std::move(client);
    ASSERT_THAT(client_->WaitForReady(absl::Seconds(30)), ::locus::testing::IsOk());
    auto uploader = client::FrameUploader::Open(*client_);
    ASSERT_THAT(uploader, ::locus::testing::IsOk());
    uploader_ = *std::move(uploader);
  }

  void TearDown() override {
    uploader_.reset();
    client_.reset();
    if (server_) server_->Signal(SIGTERM);
    if (HasFailure())
      std::printf("server log:\n%s\n", locus::testing::ReadFile(dir_ + "/server.log").c_str());
  }

  // Acquires and stores the frame of the robot standing at `body` on `feet`.
  void AcquireFrame(const sim::ScannerSimulator& scanner, const core::Pose3& body,
                    const std::vector<Eigen::Vector3d>& feet) {
    core::RobotState robot;
    robot.body_in_world = body;
    for (const Eigen::Vector3d& foot : feet) {
      core::LegState leg;
      leg.foot_in_body_m = body.inverse() * foot;
      leg.in_contact = true;
      robot.legs.push_back(leg);
    }
    ++frames_;
    const core::RangeFrame frame =
        scanner.Acquire(robot, sim::DefaultSensorInBody(), kSourceId, frames_,
                        sim::kDefaultWalkEpochNs + static_cast<int64_t>(frames_) * 2'000'000'000);
    auto ack = uploader_->SendAndWait(frame);
    ASSERT_THAT(ack, ::locus::testing::IsOk());
  }

  // The approach: the robot walks up to the start on its nominal feet, so
  // that the ground under its rear legs has been seen. Returns the body's x
  // at the last frame, `feet` the feet there.
  double Approach(const sim::HeightField& terrain, const sim::ScannerSimulator& scanner,
                  const std::vector<LegReach>& legs, double path_y_m,
                  std::vector<Eigen::Vector3d>& feet) {
    double x_m = kApproachStartXM;
    for (int i = 0; i < kApproachFrames; ++i, x_m += kStrideM) {
      feet = NominalFeet(terrain, BodyPoseAt(terrain, x_m, path_y_m), legs);
      AcquireFrame(scanner, BodyPoseAt(terrain, x_m, path_y_m), feet);
      if (HasFatalFailure()) break;
    }
    return x_m - kStrideM;
  }

  std::string address_;
  std::string dir_;
  std::optional<::locus::testing::ChildProcess> server_;
  std::unique_ptr<client::TerrainMapClient> client_;
  std::unique_ptr<client::FrameUploader> uploader_;
  uint64_t frames_ = 0;
};

}  // namespace locus::planner::testing

#endif  // LOCUS_TESTS_INTEGRATION_PLANNER_SERVER_TEST_H_
