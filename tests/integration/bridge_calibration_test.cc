// The bridge tags new frames with the calibration the server holds for its
// source, through the real programs: locus-calibrate --apply stores a fit
// with SetCalibration in the real locus-server (RocksDB store), locus-bridge
// asks for it with GetCalibration at its start and on each reconnect and
// says which calibration it uses, and the frames the store holds afterwards
// carry it (sensor_in_body, and sensor_in_world = body_in_world *
// sensor_in_body), while the frames stored before keep theirs; with
// --calibration local the bridge keeps the source's own.

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/terrain_map_client.h"
#include "core/pose.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/calibration_conversions.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "storage/rocksdb_frame_store.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::ServerProcess;
using ::testing::HasSubstr;

constexpr char kSource[] = "calib";

int ExitCode(const absl::StatusOr<int>& code) { return code.ok() ? *code : -1; }

bool SamePose(const core::Pose3& a, const core::Pose3& b) {
  return a.isApprox(b, 1e-9) || (a.matrix() - b.matrix()).norm() < 1e-9;
}

class BridgeCalibration : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/programs.log";
    store_ = dir_ + "/store";
    ASSERT_NO_FATAL_FAILURE(StartServer());
  }
  void TearDown() override { testing::KeepForALookIfFailed(dir_, log_, HasFailure()); }

  void StartServer(int port = 0) {
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + store_, dir_, log_, {}, port);
    ASSERT_THAT(server, IsOk());
    server_.emplace(*std::move(server));
  }

  std::unique_ptr<client::TerrainMapClient> Client() {
    absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
        client::TerrainMapClient::Connect(server_->address());
    EXPECT_THAT(client, IsOk());
    return client.ok() ? *std::move(client) : nullptr;
  }

  // The simulated walk's first `steps` frames (a spool resumes after those
  // taken before), to `output`.
  std::vector<std::string> BridgeArgs(int steps, std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {
        "--server", server_->address(),    "--source",    "sim",   "--scenario", "field",
        "--steps",  std::to_string(steps), "--source_id", kSource, "--spool",    dir_ + "/spool",
        "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  std::string RunBridge(int steps, std::vector<std::string> extra = {}) {
    const std::string output = absl::StrCat(dir_, "/bridge-", ++runs_, ".log");
    EXPECT_EQ(ExitCode(testing::RunProgram(LOCUS_BRIDGE_PATH, BridgeArgs(steps, extra), output,
                                           absl::Seconds(120))),
              0)
        << testing::ReadFile(output);
    return testing::ReadFile(output);
  }

  // The stored frames' calibrations, by frame id (the server stopped).
  std::vector<core::RangeFrame> StoredFrames(int count) {
    EXPECT_EQ(ExitCode(server_->Stop()), 0);
    server_.reset();
    std::vector<core::RangeFrame> frames;
    absl::StatusOr<std::unique_ptr<storage::FrameStore>> store =
        storage::OpenRocksDbFrameStore(store_);
    EXPECT_THAT(store, IsOk());
    if (!store.ok()) return frames;
    for (int id = 1; id <= count; ++id) {
      absl::StatusOr<core::PreprocessedFrame> stored =
          (*store)->Get({kSource, static_cast<uint64_t>(id)});
      EXPECT_THAT(stored, IsOk()) << "frame " << id;
      if (stored.ok()) frames.push_back(stored->frame);
    }
    return frames;
  }

  std::string dir_, log_, store_;
  std::optional<ServerProcess> server_;
  int runs_ = 0;
};

TEST_F(BridgeCalibration, FramesTakenAfterLocusCalibrateApplyCarryTheServersCalibration) {
  // Before any calibration: the simulator's own mount, and the bridge says so.
  const std::string before = RunBridge(2);
  EXPECT_THAT(before, HasSubstr("calibration: the source's own: the server has none for calib"));

  const std::string calibrate_log = dir_ + "/calibrate.log";
  ASSERT_EQ(ExitCode(testing::RunProgram(
                LOCUS_CALIBRATE_PATH,
                {"--runs", "1", "--positions", "16", "--image_px", "128", "--seed", "3", "--apply",
                 "--server", server_->address(), "--source_id", kSource},
                calibrate_log, absl::Seconds(120))),
            0)
      << testing::ReadFile(calibrate_log);
  v1::CalibrationRequest request;
  request.set_source_id(kSource);
  absl::StatusOr<v1::Calibration> applied = Client()->GetCalibration(request);
  ASSERT_THAT(applied, IsOk());
  v1::SetCalibrationRequest wire;
  *wire.mutable_calibration() = *applied;
  absl::StatusOr<proto::ParsedCalibration> fit = proto::CalibrationFromProto(wire);
  ASSERT_THAT(fit, IsOk());
  const core::Pose3 fitted = fit->calibration.sensor_in_body;
  const core::Pose3 own = sim::DefaultSensorInBody();
  std::printf(
      "locus-calibrate --apply stored t = (%.4f, %.4f, %.4f) m, %.4f m from the "
      "simulator's mount\n",
      fitted.translation().x(), fitted.translation().y(), fitted.translation().z(),
      core::TranslationDistance(fitted, own));
  ASSERT_FALSE(SamePose(fitted, own));

  // Frames 3 and 4 (the spool resumes the walk) with the server's.
  const std::string after = RunBridge(4);
  EXPECT_THAT(after, HasSubstr("calibration: the server's for calib (fitted "));
  // Frame 5 with --calibration local: the source's own again.
  const std::string local = RunBridge(5, {"--calibration", "local"});
  EXPECT_THAT(local, HasSubstr("calibration: the source's own (--calibration local)"));

  const std::vector<core::RangeFrame> frames = StoredFrames(5);
  ASSERT_EQ(frames.size(), 5u);
  for (const core::RangeFrame& frame : frames) {
    const bool servers = frame.frame_id == 3 || frame.frame_id == 4;
    EXPECT_TRUE(SamePose(frame.sensor_in_body, servers ? fitted : own))
        << "frame " << frame.frame_id << " sensor_in_body\n"
        << frame.sensor_in_body.matrix();
    EXPECT_TRUE(core::PosesAgree(frame.sensor_in_world,
                                 frame.robot.body_in_world * frame.sensor_in_body, 1e-6, 1e-6))
        << "frame " << frame.frame_id;
  }
}

TEST_F(BridgeCalibration, AReconnectedBridgeAsksAgainAndTagsTheFramesAfterWithTheNewOne) {
  const core::Pose3 own = sim::DefaultSensorInBody();
  core::Pose3 moved = own;
  moved.translation().z() += 0.04;
  // The bridge walks 32 moves at 4 a second (8 s, room for a slow restart);
  // the server restarts meanwhile with a calibration set while it was up.
  const std::string output = dir_ + "/bridge.log";
  std::vector<std::string> args = BridgeArgs(32, {"--rate_hz", "4"});
  // Not --quiet: the acks show how far it got.
  args.erase(std::find(args.begin(), args.end(), "--quiet"));
  absl::StatusOr<testing::ChildProcess> bridge =
      testing::ChildProcess::Start(LOCUS_BRIDGE_PATH, args, output);
  ASSERT_THAT(bridge, IsOk());
  const absl::Time deadline = absl::Now() + absl::Seconds(60);
  while (!absl::StrContains(testing::ReadFile(output), "frame calib/3 acked") &&
         absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(20));
  }
  ASSERT_THAT(testing::ReadFile(output), HasSubstr("frame calib/3 acked"));
  v1::SetCalibrationRequest request;
  proto::CalibrationToProto(kSource, {moved, 0.01, absl::ToUnixNanos(absl::Now())},
                            request.mutable_calibration());
  ASSERT_THAT(Client()->SetCalibration(request), IsOk());
  const int port = server_->port();
  ASSERT_THAT(server_->Kill(), IsOk());
  server_.reset();
  absl::SleepFor(absl::Milliseconds(500));
  ASSERT_NO_FATAL_FAILURE(StartServer(port));
  ASSERT_EQ(ExitCode(bridge->Wait(absl::Seconds(120))), 0) << testing::ReadFile(output);
  const std::string printed = testing::ReadFile(output);
  EXPECT_THAT(printed, HasSubstr("calibration: the server's for calib"));

  const std::vector<core::RangeFrame> frames = StoredFrames(32);
  ASSERT_EQ(frames.size(), 32u);
  // The first frames were taken with the source's own, the last with the
  // one fetched on the reconnect; none with anything else.
  std::string tags;
  for (const core::RangeFrame& frame : frames) {
    const bool is_own = SamePose(frame.sensor_in_body, own);
    const bool is_moved = SamePose(frame.sensor_in_body, moved);
    EXPECT_TRUE(is_own || is_moved) << "frame " << frame.frame_id;
    tags += is_own ? 'o' : (is_moved ? 'n' : '?');
  }
  std::printf("frames 1-32 by calibration (o: the source's own, n: the new one): %s\n",
              tags.c_str());
  EXPECT_EQ(tags.front(), 'o');
  EXPECT_EQ(tags.back(), 'n');
  EXPECT_EQ(tags.find("no"), std::string::npos) << "the new one, then the old again";
}

}  // namespace
}  // namespace locus
