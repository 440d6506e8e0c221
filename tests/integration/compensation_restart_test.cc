// What the server keeps per source survives it: the real locus-server
// process with a RocksDB store, killed (-9) and started again over the same
// store. The elevation-error controller corrects maps as before and goes on
// from the same step; the calibration the real locus-calibrate applied is
// answered as it was.

#include <memory>
#include <optional>
#include <string>

#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/drift_walk_steps.h"
#include "tests/integration/server_process.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;

constexpr char kSource[] = "sim";

class CompensationRestart : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/programs.log";
  }
  void TearDown() override {
    server_.reset();
    testing::KeepForALookIfFailed(dir_, log_, HasFailure());
  }

  std::unique_ptr<client::TerrainMapClient> StartServer() {
    auto server =
        testing::ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + dir_ + "/store", dir_, log_);
    EXPECT_THAT(server, IsOk());
    if (!server.ok()) return nullptr;
    server_.emplace(std::move(*server));
    auto client = client::TerrainMapClient::Connect(server_->address());
    EXPECT_THAT(client, IsOk());
    if (!client.ok()) return nullptr;
    EXPECT_THAT((*client)->WaitForReady(absl::Seconds(10)), IsOk());
    return *std::move(client);
  }

  v1::Compensation State(client::TerrainMapClient& client) {
    v1::CompensationRequest request;
    request.set_source_id(kSource);
    absl::StatusOr<v1::Compensation> state = client.GetCompensation(request);
    EXPECT_THAT(state, IsOk());
    return state.ok() ? *state : v1::Compensation();
  }

  std::string dir_;
  std::string log_;
  std::optional<testing::ServerProcess> server_;
};

TEST_F(CompensationRestart, TheControllerAndItsHistorySurviveAKillAndAreUsedAgain) {
  sim::DriftWalkOptions options;
  options.steps = 40;  // the temperature swings over these 40 steps
  options.image_side_px = 64;
  options.range_noise_sigma_m = 0.02;
  sim::DriftWalk walk(options, kSource);

  std::unique_ptr<client::TerrainMapClient> client = StartServer();
  ASSERT_NE(client, nullptr);
  v1::ConfigureCompensationRequest configure;
  configure.set_source_id(kSource);
  configure.set_enabled(true);
  configure.set_gain_integral(0.2);
  ASSERT_THAT(client->ConfigureCompensation(configure), IsOk());
  {
    auto uploader = client::FrameUploader::Open(*client);
    ASSERT_THAT(uploader, IsOk());
    for (int step = 1; step <= 12; ++step) {
      ASSERT_THAT(testing::TakeDriftStep(walk, **uploader, *client, kSource), IsOk());
    }
    ASSERT_THAT((*uploader)->Close(), IsOk());
  }
  const v1::Compensation before = State(*client);
  ASSERT_EQ(before.history_size(), 12);
  ASSERT_GT(before.delta_z_m(), 0.02);  // the ranges read long: the maps are raised

  ASSERT_THAT(server_->Kill(), IsOk());
  client.reset();
  client = StartServer();
  ASSERT_NE(client, nullptr);
  const v1::Compensation after = State(*client);
  EXPECT_EQ(after.SerializeAsString(), before.SerializeAsString())
      << "before: " << before.ShortDebugString() << "\nafter: " << after.ShortDebugString();

  // The correction is in force again, and the next step follows on.
  v1::ReportFootContactsRequest again;
  again.set_source_id(kSource);
  again.set_step(12);
  v1::FootContact* foot = again.add_contacts();
  foot->mutable_foot_in_world_m()->set_x(1.0);
  EXPECT_THAT(client->ReportFootContacts(again), StatusIs(absl::StatusCode::kFailedPrecondition));
  auto uploader = client::FrameUploader::Open(*client);
  ASSERT_THAT(uploader, IsOk());
  absl::StatusOr<v1::ReportFootContactsResponse> next =
      testing::TakeDriftStep(walk, **uploader, *client, kSource);
  ASSERT_THAT(next, IsOk());
  // Measured on maps that carry the correction: a step's error is small,
  // not the whole drift the correction removes.
  EXPECT_LT(std::abs(next->step_error_m()), before.delta_z_m());
  EXPECT_EQ(State(*client).last_step(), 13u);
}

TEST_F(CompensationRestart, ACalibrationLocusCalibrateAppliedSurvivesAKill) {
  std::unique_ptr<client::TerrainMapClient> client = StartServer();
  ASSERT_NE(client, nullptr);
  auto code = testing::RunProgram(LOCUS_CALIBRATE_PATH,
                                  {"--runs", "1", "--positions", "30", "--apply", "--server",
                                   server_->address(), "--source_id", kSource},
                                  log_, absl::Seconds(60));
  ASSERT_THAT(code, IsOk());
  ASSERT_EQ(*code, 0);
  v1::CalibrationRequest request;
  request.set_source_id(kSource);
  absl::StatusOr<v1::Calibration> applied = client->GetCalibration(request);
  ASSERT_THAT(applied, IsOk());
  // Near the default mount (the simulated one is off it by a few centimetres).
  EXPECT_NEAR(applied->sensor_in_body().translation_m().z(), 1.5, 0.1);
  EXPECT_GT(applied->accuracy_m(), 0.0);

  ASSERT_THAT(server_->Kill(), IsOk());
  client.reset();
  client = StartServer();
  ASSERT_NE(client, nullptr);
  absl::StatusOr<v1::Calibration> after = client->GetCalibration(request);
  ASSERT_THAT(after, IsOk());
  EXPECT_EQ(after->SerializeAsString(), applied->SerializeAsString());
}

}  // namespace
}  // namespace locus
