// Record and replay through the real programs: locus-bridge --record on a
// simulated walk into server A, then --source log into a fresh server B:
// B's maps equal A's bit for bit, and replaying into A stores nothing new.

#include <cstdio>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/bridge_sources_fixture.h"
#include "tests/integration/walk_maps.h"

namespace locus::testing {
namespace {

using ::testing::HasSubstr;

constexpr int kSteps = 6;

TEST_F(BridgeSourcesTest, ReplayingARecordedWalkIntoAFreshServerGivesTheSameMapsBitForBit) {
  const std::string a = StartServer("a");
  const std::string b = StartServer("b");
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  const std::string walk = dir_ + "/walk.lclg";
  ASSERT_EQ(
      RunBridge(a, {"--source", "sim", "--scenario", "obstacle-course", "--steps",
                    absl::StrCat(kSteps), "--noise-m", "0.02", "--seed", "5", "--record", walk}),
      0);
  ASSERT_EQ(RunBridge(b, {"--source", "log", "--log", walk, "--rate", "max"}), 0);
  EXPECT_EQ(FramesStored(a), kSteps);
  EXPECT_EQ(FramesStored(b), kSteps);

  // A world map of the ground ahead and a foothold-sized one in front of
  // the last pose, each at its own resolution.
  for (const v1::MapRequest& request : {GroundAheadOfTheWalk(), [] {
                                          v1::MapRequest near = GroundAheadOfTheWalk(6.0);
                                          near.set_resolution_m(0.025);
                                          return near;
                                        }()}) {
    absl::StatusOr<core::ElevationMap> map_a = MapOf(a, request);
    absl::StatusOr<core::ElevationMap> map_b = MapOf(b, request);
    ASSERT_THAT(map_a, IsOk());
    ASSERT_THAT(map_b, IsOk());
    EXPECT_GT(map_a->stats.cells_known, map_a->grid.size() / 2);
    EXPECT_EQ(map_b->stats.images_examined, map_a->stats.images_examined);
    EXPECT_TRUE(SameMapBitForBit(*map_a, *map_b));
  }

  // The replayed frames are the recorded ones bit for bit: server A, which
  // refuses another frame under a stored key (ALREADY_EXISTS, exit 1), acks
  // them all and stores nothing new.
  ASSERT_EQ(RunBridge(a, {"--source", "log", "--log", walk, "--rate", "max"}), 0);
  EXPECT_EQ(FramesStored(a), kSteps);
}

TEST_F(BridgeSourcesTest, ReplayAtRecordedSpeedKeepsTheWalksTwoSecondSteps) {
  const std::string a = StartServer("a");
  ASSERT_FALSE(a.empty());
  const std::string walk = dir_ + "/walk.lclg";
  ASSERT_EQ(RunBridge(a, {"--source", "sim", "--scenario", "field", "--steps", "2", "--seed", "2",
                          "--record", walk}),
            0);
  const std::string b = StartServer("b");
  ASSERT_FALSE(b.empty());
  const absl::Time start = absl::Now();
  ASSERT_EQ(RunBridge(b, {"--source", "log", "--log", walk}), 0);
  // The walk acquires a frame every 2 s: the second is sent 2 s after the
  // first.
  EXPECT_GE(absl::Now() - start, absl::Seconds(2));
  EXPECT_EQ(FramesStored(b), 2);
}

TEST_F(BridgeSourcesTest, ALogThatIsNotOneIsRefusedNamingTheFile) {
  const std::string a = StartServer("a");
  ASSERT_FALSE(a.empty());
  const std::string bogus = dir_ + "/not-a-log";
  {
    std::FILE* f = std::fopen(bogus.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("hello", f);
    std::fclose(f);
  }
  EXPECT_EQ(RunBridge(a, {"--source", "log", "--log", bogus}), 1);
  EXPECT_THAT(ReadFile(log_), HasSubstr(bogus + ": not a frame log"));
  EXPECT_EQ(RunBridge(a, {"--source", "log"}), 2);
  EXPECT_THAT(ReadFile(log_), HasSubstr("--log: required"));
}

}  // namespace
}  // namespace locus::testing
