// What the bridge shows of a run (sensor_bridge/bridge/delivery_progress.h):
// the progress line redrawn on a terminal, the progress event logged
// otherwise, and the summary.

#include "sensor_bridge/bridge/delivery_progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "program/logging.h"

namespace locus::bridge {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

BridgeCounters Counters() {
  BridgeCounters c;
  c.acquired = 12;
  c.resumed = 3;
  c.sent = 16;
  c.acked = 14;
  c.duplicates = 2;
  c.spooled = 1;
  c.retries = 1;
  c.streams = 2;
  return c;
}

// What `reporter_for` wrote to a temporary file.
std::string Output(bool terminal) {
  std::FILE* out = std::tmpfile();
  BridgeCounters counters = Counters();
  {
    ProgressReporter reporter([&counters] { return counters; }, out, terminal,
                              absl::Milliseconds(20));
    absl::SleepFor(absl::Milliseconds(110));
  }
  std::rewind(out);
  std::string text;
  for (int c; (c = std::fgetc(out)) != EOF;) text.push_back(static_cast<char>(c));
  std::fclose(out);
  return text;
}

TEST(DeliveryProgress, TheLineShowsEachCountAndTheRate) {
  EXPECT_EQ(ProgressLine(Counters(), 4.06),
            "acquired 12 | sent 16 | acked 14 | spooled 1 | dropped 0 | 4.1 frames/s");
  BridgeCounters lossy = Counters();
  lossy.refused = 1;
  lossy.damaged = 2;
  EXPECT_THAT(ProgressLine(lossy, 0.0), HasSubstr("| refused 1 | damaged 2 |"));
}

TEST(DeliveryProgress, OnATerminalTheLineIsRedrawnInPlace) {
  const std::string text = Output(true);
  EXPECT_THAT(text, StartsWith("\r\x1b[Kacquired 12 | sent 16"));
  EXPECT_GE(std::count(text.begin(), text.end(), '\r'), 3);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << "one newline, at the end";
}

TEST(DeliveryProgress, ElsewhereItIsAPeriodicLogEvent) {
  // The log writes to stderr: catch it in a file meanwhile.
  std::FILE* log = std::tmpfile();
  ASSERT_NE(log, nullptr);
  std::fflush(stderr);
  const int saved_stderr = dup(STDERR_FILENO);
  ASSERT_GE(dup2(fileno(log), STDERR_FILENO), 0);
  program::InitLogging("locus-bridge", program::LogFormat::kJson, program::LogLevel::kInfo);
  const std::string text = Output(false);
  std::fflush(stderr);
  dup2(saved_stderr, STDERR_FILENO);
  close(saved_stderr);
  program::InitLogging("locus-bridge", program::LogFormat::kText, program::LogLevel::kInfo);
  EXPECT_EQ(text, "") << "nothing is drawn on the terminal's stream";

  std::rewind(log);
  std::string logged;
  for (int c; (c = std::fgetc(log)) != EOF;) logged.push_back(static_cast<char>(c));
  std::fclose(log);
  const std::vector<std::string> lines = absl::StrSplit(logged, '\n', absl::SkipEmpty());
  EXPECT_GE(lines.size(), 3u) << logged;
  for (const std::string& line : lines) {
    EXPECT_THAT(line, StartsWith("{\"time\":\""));
    EXPECT_THAT(line, HasSubstr(R"("level":"info","program":"locus-bridge","event":"progress",)"
                                R"("acquired":12,"sent":16,"acked":14,"spooled":1,"dropped":0,)"
                                R"("refused":0,"damaged":0,"frames_per_s":)"));
    EXPECT_EQ(line.back(), '}');
  }
}

TEST(DeliveryProgress, TheSummaryCountsEverythingAndNamesWhatWasLost) {
  EXPECT_EQ(SummaryText(Counters()),
            "summary: 15 frames, 14 acked (2 duplicates), 0 refused, 1 retries, 2 streams; "
            "acquired 12, resumed 3 from the spool, dropped 0, left in the spool 1\n");
  BridgeCounters lossy = Counters();
  lossy.dropped = 4;
  lossy.refused = 1;
  EXPECT_THAT(SummaryText(lossy),
              HasSubstr("\nLOST: 5 frame(s): 1 refused by the server, 4 dropped from the spool, "
                        "0 damaged in the spool\n"));
}

}  // namespace
}  // namespace locus::bridge
