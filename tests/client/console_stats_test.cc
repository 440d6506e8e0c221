#include "client/console_stats.h"

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"

namespace locus::client {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

v1::Stats Counters(uint64_t base) {
  v1::Stats stats;
  stats.set_images_acquired(base + 10);
  stats.set_subimages_transferred(base + 20);
  stats.set_maps_built(base + 30);
  stats.set_points_computed(base * 100 + 40);
  stats.set_bytes_saved_by_subimaging(base * 1000);
  stats.set_frames_stored(base + 10);
  stats.set_frames_refused(1);
  stats.set_maps_shed(base * 2);
  stats.set_frames_shed(base + 3);
  return stats;
}

// Every field after Table 1 set to a value of its own.
v1::Stats ServerState() {
  v1::Stats stats = Counters(0);
  stats.set_server_version("0.1.0 (git 80ba43a1b2c3)");
  stats.set_uptime_s(3725.25);
  stats.set_frames_held(600);
  stats.set_cache_bytes(3 * 1024 * 1024);
  stats.set_cache_budget_bytes(256 * 1024 * 1024);
  stats.set_cache_frames(12);
  stats.set_cache_hits(30);
  stats.set_cache_misses(10);
  stats.set_map_queue_depth(5);
  stats.set_maps_running(2);
  stats.set_map_queue_capacity(1024);
  stats.set_ingest_queue_depth(7);
  stats.set_ingest_queue_capacity(64);
  stats.set_maps_shed(9);
  stats.set_frames_shed(4);
  return stats;
}

TEST(ConsoleStats, EveryCounterOfTableOneWithItsValueAndRate) {
  const std::string table = FormatStatsTable(Counters(0), Counters(5), 2.0);
  const std::vector<std::string> lines = absl::StrSplit(table, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 10u) << table;
  EXPECT_THAT(lines[0], HasSubstr("per s (2.0 s)"));
  // images acquired: 15, (15 - 10) / 2 s.
  EXPECT_THAT(lines[1], MatchesRegex("images acquired +15 +2\\.5"));
  EXPECT_THAT(lines[4], MatchesRegex("points computed +540 +250\\.0"));
  EXPECT_THAT(lines[5], MatchesRegex("bytes saved by subimaging +5000 +2500\\.0"));
  EXPECT_THAT(lines[6], MatchesRegex("frames stored +15 +2\\.5"));
  EXPECT_THAT(lines[7], MatchesRegex("frames refused +1 +0\\.0"));
  EXPECT_THAT(lines[8], MatchesRegex("maps shed +10 +5\\.0"));
  EXPECT_THAT(lines[9], MatchesRegex("frames shed +8 +2\\.5"));
}

TEST(ConsoleStats, TheServersStateShowsVersionUptimeCacheAndQueues) {
  const std::string state = FormatServerState(ServerState());
  const std::vector<std::string> lines = absl::StrSplit(state, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 6u) << state;
  EXPECT_THAT(lines[0], MatchesRegex("server version +0\\.1\\.0 \\(git 80ba43a1b2c3\\)"));
  EXPECT_THAT(lines[1], MatchesRegex("uptime +1h2m5\\.25s"));
  EXPECT_THAT(lines[2], MatchesRegex("frames held +600"));
  EXPECT_THAT(lines[3], MatchesRegex("frame cache +3\\.0 of 256\\.0 MiB, 12 frames; 30 hits, 10 "
                                     "misses \\(75\\.0% hits\\)"));
  EXPECT_THAT(lines[4], MatchesRegex("map queue +5 waiting of 1024, 2 running, 9 shed"));
  EXPECT_THAT(lines[5], MatchesRegex("ingest queue +7 waiting of 64, 4 shed"));
  // Before any frame lookup there is no ratio to show.
  EXPECT_THAT(FormatServerState(v1::Stats()), HasSubstr("(no lookups yet)"));
}

TEST(ConsoleStats, TheJsonHoldsEveryFieldAndParsesBackToTheSameStats) {
  const v1::Stats stats = ServerState();
  const std::string json = StatsToJson(stats);
  EXPECT_THAT(json, Not(HasSubstr("\n")));
  EXPECT_THAT(json, HasSubstr("\"maps_shed\":9,"));
  EXPECT_THAT(json, HasSubstr("\"server_version\":\"0.1.0 (git 80ba43a1b2c3)\""));
  v1::Stats parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed).ok()) << json;
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(parsed, stats))
      << parsed.DebugString();
  // Zeros are written too: a machine reads every field by name.
  for (int i = 0; i < v1::Stats::descriptor()->field_count(); ++i) {
    EXPECT_THAT(StatsToJson(v1::Stats()),
                HasSubstr(absl::StrCat("\"", v1::Stats::descriptor()->field(i)->name(), "\":")));
  }
}

TEST(ConsoleStats, NoIntervalGivesValuesOnlyAndACounterThatWentDownNoRate) {
  const std::string values = FormatStatsTable(Counters(5), Counters(5), 0.0);
  EXPECT_THAT(values, Not(HasSubstr("per s")));
  EXPECT_THAT(values, HasSubstr("maps built"));
  // A restarted server: counters below the first sample.
  const std::string restarted = FormatStatsTable(Counters(5), Counters(0), 1.0);
  EXPECT_THAT(restarted, MatchesRegex("(.|\n)*maps built +30 +-\n(.|\n)*"));
}

}  // namespace
}  // namespace locus::client
