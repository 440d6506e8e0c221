#include "client/console_stats.h"

#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace locus::client {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

v1::Stats Counters(uint64_t base) {
  v1::Stats stats;
  stats.set_images_acquired(base + 10);
  stats.set_subimages_transferred(base + 20);
  stats.set_maps_built(base + 30);
  stats.set_points_computed(base * 100 + 40);
  stats.set_bytes_saved_by_subimaging(base * 1000);
  stats.set_frames_stored(base + 10);
  stats.set_frames_refused(1);
  return stats;
}

TEST(ConsoleStats, EveryCounterOfTableOneWithItsValueAndRate) {
  const std::string table = FormatStatsTable(Counters(0), Counters(5), 2.0);
  const std::vector<std::string> lines = absl::StrSplit(table, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 8u) << table;
  EXPECT_THAT(lines[0], HasSubstr("per s (2.0 s)"));
  // images acquired: 15, (15 - 10) / 2 s.
  EXPECT_THAT(lines[1], MatchesRegex("images acquired +15 +2\\.5"));
  EXPECT_THAT(lines[4], MatchesRegex("points computed +540 +250\\.0"));
  EXPECT_THAT(lines[5], MatchesRegex("bytes saved by subimaging +5000 +2500\\.0"));
  EXPECT_THAT(lines[6], MatchesRegex("frames stored +15 +2\\.5"));
  EXPECT_THAT(lines[7], MatchesRegex("frames refused +1 +0\\.0"));
}

TEST(ConsoleStats, NoIntervalGivesValuesOnlyAndACounterThatWentDownNoRate) {
  const std::string values = FormatStatsTable(Counters(5), Counters(5), 0.0);
  EXPECT_THAT(values, ::testing::Not(HasSubstr("per s")));
  EXPECT_THAT(values, HasSubstr("maps built"));
  // A restarted server: counters below the first sample.
  const std::string restarted = FormatStatsTable(Counters(5), Counters(0), 1.0);
  EXPECT_THAT(restarted, MatchesRegex("(.|\n)*maps built +30 +-\n(.|\n)*"));
}

}  // namespace
}  // namespace locus::client
