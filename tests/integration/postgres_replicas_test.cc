// locus-server as replicas over one PostgreSQL + PostGIS database: two real
// server processes on their own ports, the real bridge streaming to one, the
// real client asking and watching the other. The database is a real cluster
// (tests/support/test_postgres.h).

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/postgres_database_test.h"
#include "tests/integration/server_process.h"
#include "tests/integration/walk_maps.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::RunProgram;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kSteps = 6;

class PostgresReplicas : public testing::PostgresDatabaseTest {
 protected:
  void TearDown() override {
    clients_.clear();
    for (auto& replica : replicas_) replica.reset();
    PostgresDatabaseTest::TearDown();
  }

  // Starts replica `i` on a free port over the database; its address.
  std::string StartReplica(int i) {
    auto server = testing::ServerProcess::Start(LOCUS_SERVER_PATH, "postgres:" + database_->uri(),
                                                dir_, log_);
    EXPECT_THAT(server, IsOk());
    if (!server.ok()) return "";
    replicas_[i].emplace(std::move(*server));
    return replicas_[i]->address();
  }

  int RunBridge(const std::string& address) {
    auto code = RunProgram(LOCUS_BRIDGE_PATH,
                           {"--server", address, "--source", "sim", "--scenario", "obstacle-course",
                            "--steps", std::to_string(kSteps), "--noise-m", "0.02", "--seed", "5"},
                           log_, absl::Seconds(120));
    EXPECT_THAT(code, IsOk());
    return code.ok() ? *code : -1;
  }

  // The frames the replica at `address` holds (-1 when it does not answer);
  // one client per replica for the whole test.
  int64_t FramesHeld(const std::string& address) {
    std::unique_ptr<client::TerrainMapClient>& client = clients_[address];
    if (client == nullptr) {
      auto connected = client::TerrainMapClient::Connect(address);
      if (!connected.ok() || !(*connected)->WaitForReady(absl::Seconds(10)).ok()) return -1;
      client = *std::move(connected);
    }
    auto stats = client->GetStats();
    return stats.ok() ? static_cast<int64_t>(stats->frames_held()) : -1;
  }

  std::optional<testing::ServerProcess> replicas_[2];
  std::map<std::string, std::unique_ptr<client::TerrainMapClient>> clients_;
};

TEST_F(PostgresReplicas, MapsFromEitherReplicaAreTheSameBitForBit) {
  const std::string a = StartReplica(0);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(RunBridge(a), 0);
  // B opens the database A wrote: it lists every frame A acked.
  const std::string b = StartReplica(1);
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(FramesHeld(b), kSteps);

  auto from_a = testing::RequestMap(a, testing::GroundAheadOfTheWalk());
  auto from_b = testing::RequestMap(b, testing::GroundAheadOfTheWalk());
  ASSERT_THAT(from_a, IsOk());
  ASSERT_THAT(from_b, IsOk());
  EXPECT_EQ(from_a->map.stats.images_examined, kSteps);
  EXPECT_GT(from_a->map.stats.cells_known, 0);
  EXPECT_TRUE(testing::SameMapBitForBit(from_a->map, from_b->map));

  // The bridge re-sending the walk to B stores nothing new: A's frames are
  // B's duplicates.
  ASSERT_EQ(RunBridge(b), 0);
  EXPECT_EQ(FramesHeld(b), kSteps);
  EXPECT_THAT(testing::ReadFile(log_), Not(HasSubstr("ALREADY_EXISTS")));
}

TEST_F(PostgresReplicas, ARunningReplicaHearsOfTheOthersFramesAndItsWatchFires) {
  const std::string a = StartReplica(0);
  const std::string b = StartReplica(1);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  // Keepalive off for the watch's channel: with it on, this test's process
  // aborted in gRPC (ref_counted.h:183 "prior > 0") in 2 of about 20 runs,
  // the abort session 5 saw; ClientOptions documents the switch.
  client::ClientOptions options;
  options.keepalive_time = absl::InfiniteDuration();
  auto client_b = client::TerrainMapClient::Connect(b, options);
  ASSERT_THAT(client_b, IsOk());
  ASSERT_THAT((*client_b)->WaitForReady(absl::Seconds(10)), IsOk());
  std::unique_ptr<client::ElevationMapWatch> watch =
      (*client_b)->WatchElevationMap(testing::GroundAheadOfTheWalk());
  ASSERT_THAT(watch->WaitUntilSubscribed(absl::Seconds(10)), IsOk());

  // Every frame goes to A; B hears of each through LISTEN/NOTIFY.
  ASSERT_EQ(RunBridge(a), 0);
  auto watched = watch->Next(absl::Seconds(30));
  ASSERT_THAT(watched, IsOk());
  EXPECT_GT(watched->map.stats.images_examined, 0);
  const absl::Time deadline = absl::Now() + absl::Seconds(20);
  while (FramesHeld(b) != kSteps && absl::Now() < deadline) absl::SleepFor(absl::Milliseconds(50));
  ASSERT_EQ(FramesHeld(b), kSteps);

  auto from_a = testing::RequestMap(a, testing::GroundAheadOfTheWalk());
  auto from_b = testing::RequestMap(b, testing::GroundAheadOfTheWalk());
  ASSERT_THAT(from_a, IsOk());
  ASSERT_THAT(from_b, IsOk());
  EXPECT_EQ(from_b->map.stats.images_examined, kSteps);
  EXPECT_TRUE(testing::SameMapBitForBit(from_a->map, from_b->map));
}

}  // namespace
}  // namespace locus
