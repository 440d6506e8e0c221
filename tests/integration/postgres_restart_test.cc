// The database stopped and started again under load: two real locus-server
// replicas over it, the real bridge streaming to both (round robin) and maps
// asked of both all along. While the database is down each replica says
// NOT_SERVING, refuses a frame with UNAVAILABLE and answers maps from the
// frames it has cached; once it is back they say SERVING again by
// themselves, the bridge delivers what it kept, and every acked frame is in
// the database and held by both. The cluster is this test's own
// (PostgresOwnClusterTest): stopping the fixture's would break the tests
// sharing it.

#include <atomic>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "tests/integration/child_process.h"
#include "tests/integration/postgres_database_test.h"
#include "tests/integration/postgres_replica_set.h"
#include "tests/integration/walk_maps.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus {
namespace {

using ::locus::server::testing::AwaitHealth;
using ::locus::server::testing::SendProbeFrame;
using ::locus::testing::AckedFrames;
using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr int kSteps = 50;
constexpr double kRateHz = 5.0;  // a 10 s walk, the outage inside it
constexpr int kAcksBeforeOutage = 10;
constexpr absl::Duration kOutage = absl::Seconds(4);

int ExitCode(const absl::StatusOr<int>& code) { return code.ok() ? *code : -1; }

std::shared_ptr<grpc::Channel> ChannelTo(const std::string& address) {
  return grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
}

// Maps asked of each replica in turn until stopped; the codes answered
// while the database was down and while it was up.
class MapLoad {
 public:
  explicit MapLoad(std::vector<std::string> addresses) {
    for (const std::string& address : addresses) {
      auto client = client::TerrainMapClient::Connect(address);
      if (client.ok()) clients_.push_back(*std::move(client));
    }
    thread_ = std::thread([this] { Run(); });
  }
  ~MapLoad() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  void SetDatabaseDown(bool down) { down_ = down; }
  // "OK 12, UNAVAILABLE 1" of the maps answered while the database was down
  // (`down`) or up.
  std::map<std::string, int> Codes(bool down) {
    std::lock_guard<std::mutex> lock(mu_);
    return codes_[down ? 1 : 0];
  }

 private:
  void Run() {
    for (std::size_t i = 0; !stop_; ++i) {
      const bool down = down_;
      auto map = clients_[i % clients_.size()]->GetElevationMap(testing::GroundAheadOfTheWalk(),
                                                                absl::Seconds(10));
      std::string code = absl::StatusCodeToString(map.status().code());
      if (map.ok() && map->map.stats.images_examined == 0) code = "OK but no frame";
      {
        std::lock_guard<std::mutex> lock(mu_);
        ++codes_[down ? 1 : 0][code];
      }
      absl::SleepFor(absl::Milliseconds(100));
    }
  }

  std::vector<std::unique_ptr<client::TerrainMapClient>> clients_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> down_{false};
  std::mutex mu_;
  std::map<std::string, int> codes_[2];  // guarded by mu_
  std::thread thread_;
};

std::string Tally(const std::map<std::string, int>& codes) {
  std::string text;
  for (const auto& [code, count] : codes) {
    absl::StrAppend(&text, text.empty() ? "" : ", ", code, " ", count);
  }
  return text.empty() ? "none" : text;
}

class PostgresRestart : public testing::PostgresOwnClusterTest {
 protected:
  void SetUp() override {
    PostgresOwnClusterTest::SetUp();
    if (HasFatalFailure()) return;
    replicas_ =
        std::make_unique<testing::ReplicaSet>(LOCUS_SERVER_PATH, database_->uri(), dir_, log_);
  }
  void TearDown() override {
    ResumeCluster();
    replicas_.reset();
    PostgresOwnClusterTest::TearDown();
  }

  std::unique_ptr<testing::ReplicaSet> replicas_;
};

TEST_F(PostgresRestart, ReplicasSayNotServingRefuseFramesMapFromCacheAndRecoverLosingNoAck) {
  const std::string a = replicas_->Start();
  const std::string b = replicas_->Start();
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  const std::string output = dir_ + "/bridge.log";
  absl::StatusOr<ChildProcess> bridge =
      ChildProcess::Start(LOCUS_BRIDGE_PATH,
                          {"--server", replicas_->AllAddresses(), "--source", "sim", "--scenario",
                           "obstacle-course", "--steps", std::to_string(kSteps), "--rate-hz",
                           absl::StrCat(kRateHz), "--noise-m", "0.02", "--seed", "7"},
                          output);
  ASSERT_THAT(bridge, IsOk());
  MapLoad maps({a, b});
  const absl::Time deadline = absl::Now() + absl::Seconds(120);
  while (AckedFrames(testing::ReadFile(output)).size() < kAcksBeforeOutage &&
         absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(10));
  }
  const std::size_t acked_before = AckedFrames(testing::ReadFile(output)).size();
  ASSERT_GE(acked_before, static_cast<std::size_t>(kAcksBeforeOutage));
  ASSERT_LT(acked_before, static_cast<std::size_t>(kSteps)) << "the walk ended before the outage";
  // Both have heard of (and cached) the frames acked so far.
  for (int i = 0; i < 2; ++i) {
    ASSERT_GE(replicas_->AwaitFramesHeld(i, acked_before, absl::Seconds(20)),
              static_cast<int64_t>(acked_before));
  }

  ASSERT_THAT(cluster().Halt(), IsOk());
  maps.SetDatabaseDown(true);
  const absl::Time halted = absl::Now();
  // Each replica says so, the one taking the bridge's frames and the other.
  for (const std::string& address : {a, b}) {
    const std::optional<absl::Duration> said =
        AwaitHealth(ChannelTo(address), "NOT_SERVING", absl::Seconds(10));
    EXPECT_NE(said, std::nullopt) << address << " still SERVING with the database down";
    if (said)
      std::printf("%s: NOT_SERVING %.0f ms after the database stopped\n", address.c_str(),
                  absl::ToDoubleMilliseconds(*said));
  }
  // A frame is refused UNAVAILABLE (the bridge keeps it and retries); a map
  // is built from the frames cached.
  uint64_t probe_id = 1;
  for (const std::string& address : {a, b}) {
    const v1::FrameAck refused = SendProbeFrame(ChannelTo(address), probe_id++);
    EXPECT_EQ(refused.status().code(), grpc::StatusCode::UNAVAILABLE)
        << address << ": " << refused.status().message();
    auto map = testing::RequestMap(address, testing::GroundAheadOfTheWalk());
    ASSERT_THAT(map, IsOk()) << address;
    EXPECT_GT(map->map.stats.images_examined, 0) << address;
    EXPECT_GT(map->map.stats.cells_known, 0) << address;
  }
  absl::SleepFor(kOutage - (absl::Now() - halted));

  ASSERT_THAT(cluster().Resume(), IsOk());
  maps.SetDatabaseDown(false);
  for (const std::string& address : {a, b}) {
    const std::optional<absl::Duration> back =
        AwaitHealth(ChannelTo(address), "SERVING", absl::Seconds(60));
    EXPECT_NE(back, std::nullopt) << address << " never SERVING again";
    if (back)
      std::printf("%s: SERVING %.0f ms after the database started\n", address.c_str(),
                  absl::ToDoubleMilliseconds(*back));
  }

  ASSERT_EQ(ExitCode(bridge->Wait(absl::Seconds(300))), 0) << testing::ReadFile(output);
  maps.Stop();
  const std::string said = testing::ReadFile(output);
  const auto acked = AckedFrames(said);
  std::printf("outage of %.1f s after %zu acks; the bridge acked %zu of %d frames\n",
              absl::ToDoubleSeconds(kOutage), acked_before, acked.size(), kSteps);
  const std::size_t summary = said.find("summary: ");
  if (summary != std::string::npos) {
    std::printf("bridge %s\n", said.substr(summary, said.find('\n', summary) - summary).c_str());
  }
  std::printf("maps while the database was down: %s; while up: %s\n",
              Tally(maps.Codes(true)).c_str(), Tally(maps.Codes(false)).c_str());
  EXPECT_EQ(acked.size(), static_cast<std::size_t>(kSteps));
  EXPECT_THAT(testing::AckedFramesNotReadable(database_->uri(), acked), IsEmpty());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(replicas_->AwaitFramesHeld(i, kSteps, absl::Seconds(30)), kSteps) << "replica " << i;
  }
  // Every map asked while the database was down was answered from the cache.
  const std::map<std::string, int> down = maps.Codes(true);
  EXPECT_GT(down.count("OK") ? down.at("OK") : 0, 0);
  EXPECT_EQ(down.size(), down.count("OK")) << Tally(down);

  auto from_a = testing::RequestMap(a, testing::GroundAheadOfTheWalk());
  auto from_b = testing::RequestMap(b, testing::GroundAheadOfTheWalk());
  ASSERT_THAT(from_a, IsOk());
  ASSERT_THAT(from_b, IsOk());
  EXPECT_GT(from_a->map.stats.cells_known, 0);
  EXPECT_TRUE(testing::SameMapBitForBit(from_a->map, from_b->map));
}

TEST_F(PostgresRestart, WithTheDatabaseDownAMapLeavesOutTheFramesNotCachedAndTheLogSaysSo) {
  // No cache: every frame a map needs is read from the database.
  const std::string a = replicas_->Start({"--cache_mb", "0"});
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(ExitCode(testing::RunProgram(LOCUS_BRIDGE_PATH,
                                         {"--server", a, "--source", "sim", "--scenario",
                                          "obstacle-course", "--steps", "6", "--seed", "3"},
                                         dir_ + "/bridge.log", absl::Seconds(120))),
            0);
  auto before = testing::RequestMap(a, testing::GroundAheadOfTheWalk());
  ASSERT_THAT(before, IsOk());
  ASSERT_GT(before->map.stats.cells_known, 0);

  ASSERT_THAT(cluster().Halt(), IsOk());
  auto during = testing::RequestMap(a, testing::GroundAheadOfTheWalk());
  ASSERT_THAT(cluster().Resume(), IsOk());
  ASSERT_THAT(during, IsOk());
  std::printf("no cache, database down: %ld of %ld cells known\n",
              static_cast<long>(during->map.stats.cells_known),
              static_cast<long>(before->map.stats.cells_known));
  EXPECT_EQ(during->map.stats.cells_known, 0);
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("warning: leaving frame"));

  ASSERT_NE(AwaitHealth(ChannelTo(a), "SERVING", absl::Seconds(60)), std::nullopt);
  auto after = testing::RequestMap(a, testing::GroundAheadOfTheWalk());
  ASSERT_THAT(after, IsOk());
  EXPECT_TRUE(testing::SameMapBitForBit(after->map, before->map));
}

TEST_F(PostgresRestart, AReplicaStartedWhileTheDatabaseIsDownExitsSayingUnavailable) {
  ASSERT_THAT(cluster().Halt(), IsOk());
  absl::StatusOr<int> code = testing::RunProgram(
      LOCUS_SERVER_PATH, {"--listen", "127.0.0.1:0", "--store", "postgres:" + database_->uri()},
      log_, absl::Seconds(60));
  ASSERT_THAT(cluster().Resume(), IsOk());
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 1);
  const std::string said = testing::ReadFile(log_);
  EXPECT_THAT(said, HasSubstr("start_failed"));
  EXPECT_THAT(said, HasSubstr("UNAVAILABLE"));
  EXPECT_THAT(said, HasSubstr("cannot connect to the database"));
}

}  // namespace
}  // namespace locus
