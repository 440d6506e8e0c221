// What the server keeps per source (the elevation-error controller and the
// scanner calibration) is the same on every replica over one PostgreSQL
// database: two real locus-server processes, the correction and the
// calibration set through A, then B answers the same state and the same maps
// bit for bit; and again after the database restarted while B was cut off
// (stopped, so that the notifications sent meanwhile never reach it). The
// cluster is the suite's own (PostgresOwnClusterTest): the second test stops
// it.

#include <signal.h>

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/drift_walk.h"
#include "tests/integration/postgres_database_test.h"
#include "tests/integration/postgres_replica_set.h"
#include "tests/integration/walk_maps.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;

constexpr char kSource[] = "sim";
// How long a replica may take to hear of the other's change (it takes
// milliseconds; the bound is for a loaded machine, never waited out when
// it works).
constexpr absl::Duration kHearWithin = absl::Seconds(30);

std::unique_ptr<client::TerrainMapClient> Connect(const std::string& address) {
  client::ClientOptions options;
  options.keepalive_time = absl::InfiniteDuration();  // postgres_replicas_test.cc: why
  auto client = client::TerrainMapClient::Connect(address, options);
  if (!client.ok() || !(*client)->WaitForReady(absl::Seconds(10)).ok()) return nullptr;
  return *std::move(client);
}

// The source's controller and calibration as the replica answers them,
// serialised: equal strings, equal state. An error's text when it cannot.
std::string SourceState(client::TerrainMapClient& client) {
  v1::CompensationRequest compensation;
  compensation.set_source_id(kSource);
  absl::StatusOr<v1::Compensation> controller = client.GetCompensation(compensation);
  v1::CalibrationRequest calibration;
  calibration.set_source_id(kSource);
  absl::StatusOr<v1::Calibration> mount = client.GetCalibration(calibration);
  if (!controller.ok()) return controller.status().ToString();
  return absl::StrCat(controller->ShortDebugString(), " | ",
                      mount.ok() ? mount->ShortDebugString() : mount.status().ToString());
}

// Waits (up to kHearWithin) for `b` to answer the state `a` answers.
::testing::AssertionResult SameSourceStateSoon(client::TerrainMapClient& a,
                                               client::TerrainMapClient& b) {
  const std::string want = SourceState(a);
  const absl::Time deadline = absl::Now() + kHearWithin;
  std::string got;
  do {
    got = SourceState(b);
    if (got == want) return ::testing::AssertionSuccess();
    absl::SleepFor(absl::Milliseconds(20));
  } while (absl::Now() < deadline);
  return ::testing::AssertionFailure()
         << "after " << kHearWithin << " B answers\n  " << got << "\nA answers\n  " << want;
}

// Calls `attempt` until it is not UNAVAILABLE (a pooled connection the
// restart cut is found dead by its first use) or a minute has passed.
template <typename Attempt>
absl::Status UntilAvailable(Attempt&& attempt) {
  const absl::Time deadline = absl::Now() + absl::Minutes(1);
  absl::Status status;
  do {
    status = attempt();
    if (!absl::IsUnavailable(status)) return status;
    absl::SleepFor(absl::Milliseconds(100));
  } while (absl::Now() < deadline);
  return status;
}

// The robot's side, through one replica: each step's frame stored (acked),
// then its feet reported, retrying what a database restart refused.
class Walker {
 public:
  explicit Walker(client::TerrainMapClient* client) : walk_(Options(), kSource), client_(client) {}

  absl::Status Steps(int n) {
    for (int i = 0; i < n; ++i) {
      const core::RangeFrame frame = walk_.NextFrame();
      absl::Status sent = UntilAvailable([&]() -> absl::Status {
        if (uploader_ == nullptr || !uploader_->is_open()) {
          auto opened = client::FrameUploader::Open(*client_);
          if (!opened.ok()) return opened.status();
          uploader_ = *std::move(opened);
        }
        absl::StatusOr<v1::FrameAck> ack = uploader_->SendAndWait(frame);
        // A failed stream: the frame's fate is unknown; send it again.
        if (!ack.ok() && !uploader_->is_open())
          return absl::UnavailableError(ack.status().message());
        return ack.status();
      });
      if (!sent.ok()) return sent;
      v1::ReportFootContactsRequest request;
      request.set_source_id(kSource);
      request.set_step(walk_.steps_taken());
      for (const Eigen::Vector3d& foot : walk_.FeetInContact()) {
        v1::Vector3* position = request.add_contacts()->mutable_foot_in_world_m();
        position->set_x(foot.x());
        position->set_y(foot.y());
        position->set_z(foot.z());
      }
      absl::Status reported =
          UntilAvailable([&] { return client_->ReportFootContacts(request).status(); });
      if (!reported.ok()) return reported;
    }
    return absl::OkStatus();
  }
  int steps_taken() const { return walk_.steps_taken(); }

 private:
  static sim::DriftWalkOptions Options() {
    sim::DriftWalkOptions options;
    options.steps = 40;  // the temperature swings over these 40 steps
    options.image_side_px = 64;
    options.range_noise_sigma_m = 0.02;
    return options;
  }

  sim::DriftWalk walk_;
  client::TerrainMapClient* const client_;
  std::unique_ptr<client::FrameUploader> uploader_;
};

absl::Status CloseTheLoop(client::TerrainMapClient& client, double gain_integral) {
  v1::ConfigureCompensationRequest request;
  request.set_source_id(kSource);
  request.set_enabled(true);
  request.set_gain_integral(gain_integral);
  return UntilAvailable([&] { return client.ConfigureCompensation(request).status(); });
}

// A mount `up_m` above the body, as locus-calibrate --apply would set it.
absl::Status SetMount(client::TerrainMapClient& client, double up_m, int64_t fitted_ns) {
  v1::SetCalibrationRequest request;
  v1::Calibration* calibration = request.mutable_calibration();
  calibration->set_source_id(kSource);
  calibration->mutable_sensor_in_body()->mutable_translation_m()->set_z(up_m);
  calibration->mutable_sensor_in_body()->mutable_rotation()->set_w(1.0);
  calibration->set_accuracy_m(0.01);
  calibration->set_fitted_ns(fitted_ns);
  return UntilAvailable([&] { return client.SetCalibration(request).status(); });
}

class PostgresSourceState : public testing::PostgresOwnClusterTest {
 protected:
  void SetUp() override {
    PostgresOwnClusterTest::SetUp();
    if (HasFatalFailure()) return;
    replicas_ =
        std::make_unique<testing::ReplicaSet>(LOCUS_SERVER_PATH, database_->uri(), dir_, log_);
  }
  void TearDown() override {
    ResumeCluster();
    a_.reset();
    b_.reset();
    replicas_.reset();
    PostgresOwnClusterTest::TearDown();
  }

  // Starts A and B, both before anything is configured: B learns all it
  // knows of the source while it runs.
  void StartBoth() {
    ASSERT_FALSE(replicas_->Start().empty());
    ASSERT_FALSE(replicas_->Start().empty());
    a_ = Connect(replicas_->address(0));
    b_ = Connect(replicas_->address(1));
    ASSERT_NE(a_, nullptr);
    ASSERT_NE(b_, nullptr);
  }

  // B holds A's frames and state, and both answer the same map, which the
  // correction in force raised.
  void ExpectTheSameMaps(int frames) {
    ASSERT_TRUE(SameSourceStateSoon(*a_, *b_));
    ASSERT_EQ(replicas_->AwaitFramesHeld(1, frames, kHearWithin), frames);
    v1::CompensationRequest request;
    request.set_source_id(kSource);
    absl::StatusOr<v1::Compensation> state = a_->GetCompensation(request);
    ASSERT_THAT(state, IsOk());
    EXPECT_GT(state->delta_z_m(), 0.01);  // the correction changes every KNOWN cell
    v1::MapRequest map = testing::GroundAheadOfTheWalk(8.0);
    map.set_source_id(kSource);
    auto from_a = a_->GetElevationMap(map, absl::Seconds(60));
    auto from_b = b_->GetElevationMap(map, absl::Seconds(60));
    ASSERT_THAT(from_a, IsOk());
    ASSERT_THAT(from_b, IsOk());
    EXPECT_EQ(from_b->map.stats.images_examined, from_a->map.stats.images_examined);
    EXPECT_GT(from_a->map.stats.cells_known, 0);
    EXPECT_TRUE(testing::SameMapBitForBit(from_a->map, from_b->map));
  }

  std::unique_ptr<testing::ReplicaSet> replicas_;
  std::unique_ptr<client::TerrainMapClient> a_;
  std::unique_ptr<client::TerrainMapClient> b_;
};

TEST_F(PostgresSourceState, ACorrectionAndACalibrationSetThroughOneReplicaAreTheOthersAtOnce) {
  StartBoth();
  if (HasFatalFailure()) return;
  ASSERT_THAT(CloseTheLoop(*a_, 0.2), IsOk());
  Walker walker(a_.get());
  ASSERT_THAT(walker.Steps(12), IsOk());
  ASSERT_THAT(SetMount(*a_, 1.52, 1'000), IsOk());
  ExpectTheSameMaps(walker.steps_taken());
}

TEST_F(PostgresSourceState, AReplicaCutOffWhileTheDatabaseRestartedRereadsEverySource) {
  StartBoth();
  if (HasFatalFailure()) return;
  ASSERT_THAT(CloseTheLoop(*a_, 0.2), IsOk());
  Walker walker(a_.get());
  ASSERT_THAT(walker.Steps(6), IsOk());
  ASSERT_THAT(SetMount(*a_, 1.52, 1'000), IsOk());
  ASSERT_TRUE(SameSourceStateSoon(*a_, *b_));

  // B frozen: its connections die with the database and it cannot listen
  // again before A has changed everything.
  const pid_t b_pid = replicas_->replica(1).pid();
  ASSERT_EQ(::kill(b_pid, SIGSTOP), 0);
  const absl::Status halted = cluster().Halt();
  const absl::Status resumed = cluster().Resume();
  if (halted.ok() && resumed.ok()) {
    EXPECT_THAT(CloseTheLoop(*a_, 0.3), IsOk());
    EXPECT_THAT(walker.Steps(6), IsOk());
    EXPECT_THAT(SetMount(*a_, 1.48, 2'000), IsOk());
  }
  ASSERT_EQ(::kill(b_pid, SIGCONT), 0);
  ASSERT_THAT(halted, IsOk());
  ASSERT_THAT(resumed, IsOk());

  ExpectTheSameMaps(walker.steps_taken());
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("replica_feed_lost"));
}

}  // namespace
}  // namespace locus
