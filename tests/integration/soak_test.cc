// A short soak through the real programs (tests/bench/soak.cc, locus_soak):
// 75 s of foothold maps at 5/s while the bridge ingests at 8 Hz, four times
// the scanner's rate, into a server with a 160 MiB frame cache (full after
// about 200 frames). No request may fail but by intended shedding
// (RESOURCE_EXHAUSTED), every walk must be delivered whole, and the server's
// RSS may grow by at most 96 MB after the first 37 s: a leak of the decoded
// frames (about 0.5 MB each, 300 ingested in that half) would pass it. RSS
// does grow beyond the full cache (33 MB at 5 frames/s on a loaded machine,
// 56 MB at 8.5 frames/s on a quiet one, cause not yet found), so flatness
// is not what this asserts. No timing is asserted: the figures are printed
// for a look (the machines are shared and noisy).

#include <cstdio>
#include <string>

#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;

TEST(Soak, MapsAndFastIngestTogetherFailNothingButSheddingAndKeepRssBounded) {
  const std::string dir = testing::MakeTempDir();
  const std::string log = dir + "/soak.log";
  const absl::StatusOr<int> code = testing::RunProgram(
      LOCUS_SOAK_PATH,
      {"--duration_s", "75", "--ingest_hz", "8", "--map_rate", "5", "--concurrency", "4",
       "--interval_s", "25", "--sample_s", "5", "--max_rss_growth_mb", "96", "--cache_mb", "160"},
      log, absl::Seconds(400));
  const std::string printed = testing::ReadFile(log);
  std::printf("%s", printed.c_str());
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 0);
  EXPECT_THAT(printed, HasSubstr(" 0 other errors"));
  EXPECT_THAT(printed, HasSubstr(", 0 failed\n"));
  EXPECT_THAT(printed, HasSubstr("soak: OK"));
}

}  // namespace
}  // namespace locus
