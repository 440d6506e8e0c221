// kill -9 of a locus-server replica while the real bridge streams into it,
// three times, the bridge given both replicas (round robin; the killed one
// started again on its port before the next kill): it carries on to the other,
// and every frame it was told was acked is in the database, readable, held
// by the surviving replica, whose map is bit-identical to that of a server
// that was never killed. Real processes over a real PostgreSQL cluster (the
// `postgres` fixture).

#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/postgres_database_test.h"
#include "tests/integration/postgres_replica_set.h"
#include "tests/integration/server_process.h"
#include "tests/integration/walk_maps.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus {
namespace {

using ::locus::testing::AckedFrames;
using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

// Frames the bridge streams. While a killed replica starts again the bridge
// goes on streaming to the other one (12-16 frames in a loaded CI run, whose
// 40-frame walk then ended before the third kill): room for that after
// every kill.
constexpr int kSteps = 80;
// Three kills, each after 3-7 more frames acked, then 0-250 ms into the next
// one's upload, preprocessing or commit.
constexpr int kKills = 3;
constexpr std::size_t kMinAcks = 3;
constexpr std::size_t kMaxAcks = 7;
constexpr int kMaxExtraDelayMs = 250;
constexpr uint32_t kKillSeed = 15;

int ExitCode(const absl::StatusOr<int>& code) { return code.ok() ? *code : -1; }

class PostgresFailover : public testing::PostgresDatabaseTest {
 protected:
  void SetUp() override {
    PostgresDatabaseTest::SetUp();
    if (HasFatalFailure()) return;
    replicas_ =
        std::make_unique<testing::ReplicaSet>(LOCUS_SERVER_PATH, database_->uri(), dir_, log_);
  }
  void TearDown() override {
    replicas_.reset();
    PostgresDatabaseTest::TearDown();
  }

  absl::StatusOr<ChildProcess> StartBridge(const std::string& servers, const std::string& output) {
    return ChildProcess::Start(
        LOCUS_BRIDGE_PATH,
        {"--server", servers, "--source", "sim", "--scenario", "obstacle-course", "--steps",
         std::to_string(kSteps), "--noise-m", "0.02", "--seed", "11"},
        output);
  }

  // The replica the bridge's stream goes to: the one that stored frames
  // (-1 while neither has).
  int StreamedTo() {
    for (int i = 0; i < 2; ++i) {
      absl::StatusOr<v1::Stats> stats = replicas_->Stats(i);
      if (stats.ok() && stats->frames_stored() > 0) return i;
    }
    return -1;
  }

  std::unique_ptr<testing::ReplicaSet> replicas_;
};

TEST_F(PostgresFailover, KillNineOfTheReplicaTakingFramesLosesNoAckedFrameAndTheBridgeGoesOn) {
  ASSERT_FALSE(replicas_->Start().empty());
  ASSERT_FALSE(replicas_->Start().empty());
  const std::string output = dir_ + "/bridge.log";
  absl::StatusOr<ChildProcess> bridge = StartBridge(replicas_->AllAddresses(), output);
  ASSERT_THAT(bridge, IsOk());
  const auto acked_now = [&] { return AckedFrames(testing::ReadFile(output)).size(); };

  // Each kill strikes the replica the stream is on; the bridge moves to the
  // other, and the killed one comes back on its port once it has.
  std::mt19937 random(kKillSeed);
  int a = -1;
  for (int kill = 1; kill <= kKills; ++kill) {
    const std::size_t wanted =
        acked_now() + std::uniform_int_distribution<std::size_t>(kMinAcks, kMaxAcks)(random);
    const int extra_ms = std::uniform_int_distribution<int>(0, kMaxExtraDelayMs)(random);
    const absl::Time deadline = absl::Now() + absl::Seconds(120);
    while (acked_now() < wanted && absl::Now() < deadline) absl::SleepFor(absl::Milliseconds(2));
    absl::SleepFor(absl::Milliseconds(extra_ms));
    a = a == -1 ? StreamedTo() : 1 - a;
    ASSERT_NE(a, -1) << "neither replica stored a frame:\n" << testing::ReadFile(output);
    absl::StatusOr<v1::Stats> before_kill = replicas_->Stats(a);
    ASSERT_THAT(before_kill, IsOk());
    ASSERT_GT(before_kill->frames_stored(), 0u)
        << "kill " << kill << ": the stream is not on " << a;
    ASSERT_THAT(replicas_->replica(a).Kill(), IsOk());
    const std::size_t acked_at_kill = acked_now();
    std::printf("kill %d of %d: replica %d after %zu acks + %d ms (%zu acked by then)\n", kill,
                kKills, a, wanted, extra_ms, acked_at_kill);
    ASSERT_LT(acked_at_kill, static_cast<std::size_t>(kSteps))
        << "the walk ended before kill " << kill;
    if (kill == kKills) break;
    // The bridge has moved to the other replica: it stores frames there.
    const int b = 1 - a;
    const uint64_t stored_before =
        replicas_->Stats(b).ok() ? replicas_->Stats(b)->frames_stored() : 0;
    const absl::Time moved_by = absl::Now() + absl::Seconds(60);
    while (absl::Now() < moved_by) {
      absl::StatusOr<v1::Stats> stats = replicas_->Stats(b);
      if (stats.ok() && stats->frames_stored() > stored_before) break;
      absl::SleepFor(absl::Milliseconds(10));
    }
    ASSERT_TRUE(replicas_->Restart(a)) << "replica " << a << " did not start again";
  }
  const int b = 1 - a;

  // The bridge carries on to B and finishes the walk.
  ASSERT_EQ(ExitCode(bridge->Wait(absl::Seconds(300))), 0) << testing::ReadFile(output);
  const std::string said = testing::ReadFile(output);
  const auto acked = AckedFrames(said);
  int duplicates = 0;
  for (const auto& [key, frame] : acked) duplicates += frame.duplicate ? 1 : 0;
  std::printf(
      "after %d kills the bridge acked %zu of %d frames, %d of them duplicates (stored by a "
      "killed replica, its ack lost)\n",
      kKills, acked.size(), kSteps, duplicates);
  EXPECT_EQ(acked.size(), static_cast<std::size_t>(kSteps));
  EXPECT_THAT(said, HasSubstr(absl::StrCat("summary: ", kSteps, " frames, ", kSteps, " acked")));
  absl::StatusOr<v1::Stats> b_stats = replicas_->Stats(b);
  ASSERT_THAT(b_stats, IsOk());
  EXPECT_GT(b_stats->frames_stored(), 0u) << "B took no frame: the bridge never failed over";

  // Every acked frame is in the database, its record intact, and held by B.
  EXPECT_THAT(testing::AckedFramesNotReadable(database_->uri(), acked), IsEmpty());
  EXPECT_EQ(replicas_->AwaitFramesHeld(b, kSteps, absl::Seconds(20)), kSteps);

  // B's map equals, bit for bit, that of a server that was never killed.
  const absl::StatusOr<client::ElevationMapReply> map =
      testing::RequestMap(replicas_->address(b), testing::GroundAheadOfTheWalk());
  ASSERT_THAT(map, IsOk());
  absl::StatusOr<testing::ServerProcess> reference =
      testing::ServerProcess::Start(LOCUS_SERVER_PATH, "memory", dir_, log_);
  ASSERT_THAT(reference, IsOk());
  absl::StatusOr<ChildProcess> reference_bridge =
      StartBridge(reference->address(), dir_ + "/bridge-reference.log");
  ASSERT_THAT(reference_bridge, IsOk());
  ASSERT_EQ(ExitCode(reference_bridge->Wait(absl::Seconds(300))), 0);
  const absl::StatusOr<client::ElevationMapReply> expected =
      testing::RequestMap(reference->address(), testing::GroundAheadOfTheWalk());
  ASSERT_THAT(expected, IsOk());
  EXPECT_GT(map->map.stats.cells_known, 0);
  EXPECT_EQ(map->map.stats.images_examined, expected->map.stats.images_examined);
  EXPECT_TRUE(testing::SameMapBitForBit(map->map, expected->map));
}

}  // namespace
}  // namespace locus
