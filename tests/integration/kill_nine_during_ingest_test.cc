// kill -9 of the real locus-server (RocksDB store) while the real
// locus-bridge streams a simulated walk into it, six times at seeded random
// points: after each kill `locus-store verify` finds the store whole, the
// restarted server holds every frame acked before the kill with its content
// unchanged (the next bridge run re-sends the walk from its start, and each
// of those frames comes back duplicate=true, which the store answers only
// for the same tags and samples bit for bit), and once the walk is complete
// its map is bit-identical to the map of a server that was never killed.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/integration/walk_maps.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;
using ::locus::testing::ServerProcess;
using ::testing::HasSubstr;

constexpr int kKills = 6;
constexpr int kSteps = 40;
// Where the kills land: after 1-5 frames newly acked in the round, then
// 0-60 ms into the next frame's upload, preprocessing or synced write.
constexpr uint32_t kKillSeed = 14;
constexpr int kMaxNewAcksPerRound = 5;
constexpr int kMaxExtraDelayMs = 60;

// What one bridge run printed: frame id -> duplicate, for each acked frame.
std::map<uint64_t, bool> AckedFrames(const std::string& bridge_output) {
  std::map<uint64_t, bool> acked;
  static const std::regex kAcked(R"(frame [^ ]*/(\d+) acked duplicate=(true|false))");
  std::istringstream lines(bridge_output);
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_search(line, match, kAcked)) {
      acked[std::stoull(match[1])] = match[2] == "true";
    }
  }
  return acked;
}

int NewAcks(const std::map<uint64_t, bool>& acked) {
  int fresh = 0;
  for (const auto& [id, duplicate] : acked) fresh += duplicate ? 0 : 1;
  return fresh;
}

// The exit code, or -1 when the program could not be waited for.
int ExitCode(const absl::StatusOr<int>& code) { return code.ok() ? *code : -1; }

class KillNineDuringIngest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/programs.log";
  }
  void TearDown() override { testing::KeepForALookIfFailed(dir_, log_, HasFailure()); }

  std::optional<ServerProcess> StartServer(const std::string& store_spec) {
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(LOCUS_SERVER_PATH, store_spec, dir_, log_);
    EXPECT_THAT(server, IsOk());
    if (!server.ok()) return std::nullopt;
    return std::move(*server);
  }

  // The bridge streaming the whole walk; one try per frame, so it stops at
  // once when its server dies.
  absl::StatusOr<ChildProcess> StartBridge(const std::string& address, const std::string& output) {
    return ChildProcess::Start(
        LOCUS_BRIDGE_PATH,
        {"--server", address, "--source", "sim", "--scenario", "obstacle-course", "--steps",
         std::to_string(kSteps), "--noise-m", "0.02", "--seed", "11", "--max_attempts", "1"},
        output);
  }

  std::string dir_;
  std::string log_;
};

TEST_F(KillNineDuringIngest, EveryAckedFrameSurvivesWholeAndTheMapIsBitIdentical) {
  const std::string store = dir_ + "/store";
  std::mt19937 random(kKillSeed);
  std::set<uint64_t> acked;  // acked OK before some kill, or after
  for (int kill = 1; kill <= kKills; ++kill) {
    std::optional<ServerProcess> server = StartServer("rocksdb:" + store);
    ASSERT_TRUE(server.has_value());
    const std::string output = absl::StrCat(dir_, "/bridge-", kill, ".log");
    absl::StatusOr<ChildProcess> bridge = StartBridge(server->address(), output);
    ASSERT_THAT(bridge, IsOk());

    const int new_acks = std::uniform_int_distribution<int>(1, kMaxNewAcksPerRound)(random);
    const int extra_ms = std::uniform_int_distribution<int>(0, kMaxExtraDelayMs)(random);
    const absl::Time deadline = absl::Now() + absl::Seconds(120);
    while (NewAcks(AckedFrames(testing::ReadFile(output))) < new_acks && absl::Now() < deadline) {
      absl::SleepFor(absl::Milliseconds(2));
    }
    ASSERT_GE(NewAcks(AckedFrames(testing::ReadFile(output))), new_acks)
        << "kill " << kill << ": the bridge never got that far:\n"
        << testing::ReadFile(output);
    absl::SleepFor(absl::Milliseconds(extra_ms));
    ASSERT_THAT(server->Kill(), IsOk());
    // Acks the bridge got before the kill are printed by now.
    const int bridge_code = ExitCode(bridge->Wait(absl::Seconds(30)));
    const std::map<uint64_t, bool> round = AckedFrames(testing::ReadFile(output));
    std::printf(
        "kill %d of %d: after %d new acks + %d ms; the bridge saw %zu acks (%d new), "
        "exit %d\n",
        kill, kKills, new_acks, extra_ms, round.size(), NewAcks(round), bridge_code);
    EXPECT_LT(round.size(), static_cast<std::size_t>(kSteps)) << "the walk ended before the kill";
    // Every frame acked before this round was re-sent first and is stored.
    for (const uint64_t id : acked) {
      ASSERT_TRUE(round.contains(id)) << "kill " << kill << ": frame " << id << " not re-sent";
      EXPECT_TRUE(round.at(id)) << "kill " << kill << ": frame " << id
                                << " was acked before, then stored anew (it had been lost)";
    }
    for (const auto& [id, duplicate] : round) acked.insert(id);

    // No record is damaged: the torn last write of a crash is never acked
    // and does not count.
    const std::string verify_log = absl::StrCat(dir_, "/verify-", kill, ".log");
    const absl::StatusOr<int> verified =
        testing::RunProgram(LOCUS_STORE_PATH, {"verify", store}, verify_log, absl::Seconds(60));
    ASSERT_THAT(verified, IsOk());
    const std::string report = testing::ReadFile(verify_log);
    EXPECT_EQ(*verified, 0) << report;
    EXPECT_THAT(report, HasSubstr(" 0 corrupt, 0 unreadable, 0 with a damaged index entry"));
    EXPECT_THAT(report, HasSubstr("\nhealthy\n")) << report;
  }

  // The walk completed on the store that was killed six times...
  std::optional<ServerProcess> server = StartServer("rocksdb:" + store);
  ASSERT_TRUE(server.has_value());
  const std::string last_output = dir_ + "/bridge-last.log";
  absl::StatusOr<ChildProcess> bridge = StartBridge(server->address(), last_output);
  ASSERT_THAT(bridge, IsOk());
  ASSERT_EQ(ExitCode(bridge->Wait(absl::Seconds(300))), 0) << testing::ReadFile(last_output);
  const std::map<uint64_t, bool> last = AckedFrames(testing::ReadFile(last_output));
  ASSERT_EQ(last.size(), static_cast<std::size_t>(kSteps));
  for (const uint64_t id : acked) EXPECT_TRUE(last.at(id)) << "frame " << id << " was lost";
  const absl::StatusOr<client::ElevationMapReply> map =
      testing::RequestMap(server->address(), testing::GroundAheadOfTheWalk());
  ASSERT_THAT(map, IsOk());

  // ... and on a server that never stopped.
  std::optional<ServerProcess> reference = StartServer("memory");
  ASSERT_TRUE(reference.has_value());
  absl::StatusOr<ChildProcess> reference_bridge =
      StartBridge(reference->address(), dir_ + "/bridge-reference.log");
  ASSERT_THAT(reference_bridge, IsOk());
  ASSERT_EQ(ExitCode(reference_bridge->Wait(absl::Seconds(300))), 0);
  const absl::StatusOr<client::ElevationMapReply> expected =
      testing::RequestMap(reference->address(), testing::GroundAheadOfTheWalk());
  ASSERT_THAT(expected, IsOk());

  std::printf(
      "after %d kills: %zu frames acked before a kill, map %dx%d, %ld KNOWN, %d frames "
      "examined\n",
      kKills, acked.size(), map->map.grid.rows, map->map.grid.cols,
      static_cast<long>(map->map.stats.cells_known), map->map.stats.images_examined);
  EXPECT_GT(map->map.stats.cells_known, 0);
  EXPECT_EQ(map->map.stats.images_examined, expected->map.stats.images_examined);
  EXPECT_TRUE(testing::SameMapBitForBit(map->map, expected->map));
  EXPECT_EQ(ExitCode(server->Stop()), 0);
  EXPECT_EQ(ExitCode(reference->Stop()), 0);
}

}  // namespace
}  // namespace locus
