// Delivery that loses nothing, through the real programs: locus-bridge with
// an on-disk spool streams a simulated walk into the real locus-server
// (RocksDB store) while either of them is killed with kill -9, and
// afterwards `locus-store verify` counts every frame of the walk exactly
// once and the bridge's summary says nothing was lost. Also: SIGTERM exits
// 0 and a restart resumes the spool; a full spool drops its oldest frames,
// says so and exits 1; the walking system's trigger socket, called from
// this process, takes one frame per move.

#include <signal.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/bridge/trigger_socket.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;
using ::locus::testing::ServerProcess;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kSource[] = "walk";

// How many times each frame id was acked in `output` (any run's lines).
std::map<uint64_t, int> AckCounts(const std::string& output) {
  static const std::regex kAcked(R"(frame walk/(\d+) acked duplicate=)");
  std::map<uint64_t, int> counts;
  for (std::sregex_iterator it(output.begin(), output.end(), kAcked), end; it != end; ++it) {
    ++counts[std::stoull((*it)[1])];
  }
  return counts;
}

// The number after `label` in the bridge's summary line ("acquired 12").
int64_t SummaryCount(const std::string& output, const std::string& label) {
  const std::regex pattern("summary: .*" + label + " (\\d+)");
  std::smatch match;
  if (!std::regex_search(output, match, pattern)) return -1;
  return std::stoll(match[1]);
}

int ExitCode(const absl::StatusOr<int>& code) { return code.ok() ? *code : -1; }

class BridgeSpool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/programs.log";
    store_ = dir_ + "/store";
    spool_ = dir_ + "/spool";
  }
  void TearDown() override { testing::KeepForALookIfFailed(dir_, log_, HasFailure()); }

  void StartServer(int port = 0) {
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + store_, dir_, log_, {}, port);
    ASSERT_THAT(server, IsOk());
    server_.emplace(*std::move(server));
  }
  void KillServer() {
    ASSERT_THAT(server_->Kill(), IsOk());
    server_.reset();
  }
  void StopServer() {
    EXPECT_EQ(ExitCode(server_->Stop()), 0);
    server_.reset();
  }
  // A port where no server listens yet (one was there and stopped).
  int VacantPort() {
    StartServer();
    const int port = server_->port();
    StopServer();
    return port;
  }

  // The bridge walking `steps` frames into 127.0.0.1:port, spooled in spool_,
  // output appended to `output`.
  absl::StatusOr<ChildProcess> StartBridge(int port, int steps, const std::string& output,
                                           std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--server",
                                     absl::StrCat("127.0.0.1:", port),
                                     "--source",
                                     "sim",
                                     "--scenario",
                                     "obstacle-course",
                                     "--steps",
                                     std::to_string(steps),
                                     "--seed",
                                     "4",
                                     "--source_id",
                                     kSource,
                                     "--spool",
                                     spool_,
                                     "--connect_timeout_s",
                                     "0.5",
                                     "--progress_interval_s",
                                     "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    return ChildProcess::Start(LOCUS_BRIDGE_PATH, args, output);
  }

  // Frames waiting in the spool's directory.
  int SpooledFiles() const {
    std::error_code error;
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(spool_ + "/frames", error)) {
      files += entry.path().extension() == ".frame";
    }
    return files;
  }

  void WaitForAcks(const std::string& output, std::size_t acks, absl::Duration timeout) {
    const absl::Time deadline = absl::Now() + timeout;
    while (AckCounts(testing::ReadFile(output)).size() < acks && absl::Now() < deadline) {
      absl::SleepFor(absl::Milliseconds(5));
    }
    ASSERT_GE(AckCounts(testing::ReadFile(output)).size(), acks) << testing::ReadFile(output);
  }

  // `locus-store verify`: how many frames of the walk the store holds (the
  // store is keyed by (source, frame id): each at most once).
  int64_t StoredFrames() {
    const std::string report_path = dir_ + "/verify.log";
    std::filesystem::remove(report_path);
    const absl::StatusOr<int> code =
        testing::RunProgram(LOCUS_STORE_PATH, {"verify", store_}, report_path, absl::Seconds(60));
    const std::string report = testing::ReadFile(report_path);
    EXPECT_EQ(ExitCode(code), 0) << report;
    EXPECT_THAT(report, HasSubstr("\nhealthy\n"));
    std::smatch match;
    if (!std::regex_search(report, match, std::regex("source \"walk\": (\\d+) ok"))) return 0;
    return std::stoll(match[1]);
  }

  std::string dir_, log_, store_, spool_;
  std::optional<ServerProcess> server_;
};

TEST_F(BridgeSpool, ServerKilledTwiceDuringA200FrameWalkEveryFrameStoredOnceNoneLost) {
  constexpr int kSteps = 200;
  ASSERT_NO_FATAL_FAILURE(StartServer());
  const int port = server_->port();
  const std::string output = dir_ + "/bridge.log";
  absl::StatusOr<ChildProcess> bridge = StartBridge(port, kSteps, output);
  ASSERT_THAT(bridge, IsOk());
  for (const std::size_t kill_after : {40u, 110u}) {
    ASSERT_NO_FATAL_FAILURE(WaitForAcks(output, kill_after, absl::Seconds(60)));
    ASSERT_NO_FATAL_FAILURE(KillServer());
    const std::size_t acked_at_kill = AckCounts(testing::ReadFile(output)).size();
    absl::SleepFor(absl::Milliseconds(700));  // the bridge acquires into its spool meanwhile
    const int waiting = SpooledFiles();
    ASSERT_NO_FATAL_FAILURE(StartServer(port));
    std::printf(
        "server killed after %zu acks, restarted 0.7 s later with %d frames waiting in "
        "the bridge's spool\n",
        acked_at_kill, waiting);
  }
  ASSERT_EQ(ExitCode(bridge->Wait(absl::Seconds(120))), 0) << testing::ReadFile(output);
  const std::string printed = testing::ReadFile(output);
  const std::map<uint64_t, int> acks = AckCounts(printed);
  std::smatch summary;
  std::regex_search(printed, summary, std::regex("summary: [^\n]*"));
  std::printf("%s\n", summary.str().c_str());
  EXPECT_EQ(acks.size(), static_cast<std::size_t>(kSteps));
  EXPECT_EQ(acks.begin()->first, 1u);
  EXPECT_EQ(acks.rbegin()->first, static_cast<uint64_t>(kSteps));
  EXPECT_EQ(SummaryCount(printed, "acquired"), kSteps);
  EXPECT_EQ(SummaryCount(printed, "dropped"), 0);
  EXPECT_EQ(SummaryCount(printed, "left in the spool"), 0);
  EXPECT_THAT(printed, HasSubstr(" 0 refused"));
  EXPECT_THAT(printed, Not(HasSubstr("LOST")));
  EXPECT_THAT(printed, HasSubstr("not acked: "));  // it did ride the kills out
  StopServer();
  EXPECT_EQ(StoredFrames(), kSteps);
}

TEST_F(BridgeSpool, BridgeKilledMidWalkResumesFromItsSpoolNothingLostOrRepeated) {
  constexpr int kSteps = 60;
  const int port = VacantPort();  // down at first: frames pile up in the spool
  const std::string first = dir_ + "/bridge-1.log";
  int spooled_at_kill = 0;
  {
    absl::StatusOr<ChildProcess> bridge = StartBridge(port, kSteps, first);
    ASSERT_THAT(bridge, IsOk());
    const absl::Time deadline = absl::Now() + absl::Seconds(60);
    while (SpooledFiles() < 15 && absl::Now() < deadline) absl::SleepFor(absl::Milliseconds(20));
    ASSERT_GE(SpooledFiles(), 15);
    ASSERT_NO_FATAL_FAILURE(StartServer(port));
    ASSERT_NO_FATAL_FAILURE(WaitForAcks(first, 5, absl::Seconds(60)));
    bridge->Signal(SIGKILL);
    EXPECT_EQ(ExitCode(bridge->Wait(absl::Seconds(10))), 128 + SIGKILL);
    spooled_at_kill = SpooledFiles();
  }
  const std::size_t acked_before = AckCounts(testing::ReadFile(first)).size();
  const std::string second = dir_ + "/bridge-2.log";
  absl::StatusOr<ChildProcess> bridge = StartBridge(port, kSteps, second);
  ASSERT_THAT(bridge, IsOk());
  ASSERT_EQ(ExitCode(bridge->Wait(absl::Seconds(120))), 0) << testing::ReadFile(second);
  const std::string printed = testing::ReadFile(second);
  std::smatch resumed;
  ASSERT_TRUE(std::regex_search(printed, resumed,
                                std::regex("spool_resumed spool=\\S+ waiting=(\\d+) "
                                           "resumes_after_frame=(\\d+)")))
      << printed;
  const int64_t waiting = std::stoll(resumed[1]);
  const int64_t position = std::stoll(resumed[2]);
  std::printf(
      "bridge killed after %zu acks with %d frame files in its spool: %ld frames "
      "resumed, the walk resumed after frame %ld\n",
      acked_before, spooled_at_kill, static_cast<long>(waiting), static_cast<long>(position));
  EXPECT_GT(waiting, 0);
  std::smatch summary;
  std::regex_search(printed, summary, std::regex("summary: [^\n]*"));
  std::printf("restarted bridge: %s\n", summary.str().c_str());
  // The first run took `position` frames, the second the rest: none twice.
  EXPECT_EQ(position + SummaryCount(printed, "acquired"), kSteps);
  EXPECT_EQ(SummaryCount(printed, "resumed"), waiting);
  EXPECT_EQ(SummaryCount(printed, "dropped"), 0);
  EXPECT_THAT(printed, Not(HasSubstr("LOST")));
  // The spool's totals over both runs, the killed one included: every frame
  // taken once and acked once (one acked by both runs counts once).
  std::smatch totals;
  ASSERT_TRUE(std::regex_search(printed, totals, std::regex("spool, every run: [^\n]*")))
      << printed;
  std::printf("restarted bridge: %s\n", totals.str().c_str());
  EXPECT_THAT(totals.str(), HasSubstr(absl::StrCat(kSteps, " taken, ", kSteps, " acked (")));
  EXPECT_THAT(totals.str(), HasSubstr("0 refused, 0 dropped, 0 damaged, 0 waiting"));
  // Every frame acked by one run or the other. A frame acked by both is one
  // the first run had delivered but not yet removed when it died; acked
  // duplicate=true the second time, as is one stored whose ack was lost.
  std::map<uint64_t, int> acks = AckCounts(testing::ReadFile(first));
  for (const auto& [id, count] : AckCounts(printed)) acks[id] += count;
  EXPECT_EQ(acks.size(), static_cast<std::size_t>(kSteps));
  int repeated = 0;
  for (const auto& [id, count] : acks) repeated += count - 1;
  EXPECT_LE(repeated, 1);
  std::smatch duplicates;
  ASSERT_TRUE(std::regex_search(printed, duplicates, std::regex("acked \\((\\d+) duplicates")));
  EXPECT_LE(std::stoi(duplicates[1]), 2);
  StopServer();
  EXPECT_EQ(StoredFrames(), kSteps);
}

TEST_F(BridgeSpool, SigtermExitsZeroKeepingTheSpoolAndARestartDeliversIt) {
  constexpr int kSteps = 12;
  const int port = VacantPort();  // the server is down: frames wait in the spool
  const std::string first = dir_ + "/bridge-1.log";
  absl::StatusOr<ChildProcess> bridge = StartBridge(port, kSteps, first, {"--rate_hz", "20"});
  ASSERT_THAT(bridge, IsOk());
  const absl::Time deadline = absl::Now() + absl::Seconds(60);
  while (SpooledFiles() < 5 && absl::Now() < deadline) absl::SleepFor(absl::Milliseconds(20));
  ASSERT_GE(SpooledFiles(), 5);
  bridge->Signal(SIGTERM);
  EXPECT_EQ(ExitCode(bridge->Wait(absl::Seconds(20))), 0) << testing::ReadFile(first);
  const std::string stopped = testing::ReadFile(first);
  EXPECT_THAT(stopped, HasSubstr("stopping signal=SIGTERM"));
  const int64_t left = SummaryCount(stopped, "left in the spool");
  const int64_t acquired = SummaryCount(stopped, "acquired");
  std::printf("SIGTERM with the server down: %ld acquired, %ld left in the spool\n",
              static_cast<long>(acquired), static_cast<long>(left));
  EXPECT_GE(left, 5);
  EXPECT_EQ(left, acquired);

  ASSERT_NO_FATAL_FAILURE(StartServer(port));
  const std::string second = dir_ + "/bridge-2.log";
  absl::StatusOr<ChildProcess> restarted = StartBridge(port, kSteps, second);
  ASSERT_THAT(restarted, IsOk());
  ASSERT_EQ(ExitCode(restarted->Wait(absl::Seconds(120))), 0) << testing::ReadFile(second);
  const std::string resumed = testing::ReadFile(second);
  EXPECT_EQ(SummaryCount(resumed, "resumed"), left);
  EXPECT_EQ(SummaryCount(resumed, "acquired"), kSteps - acquired);
  EXPECT_EQ(AckCounts(resumed).size(), static_cast<std::size_t>(kSteps));
  StopServer();
  EXPECT_EQ(StoredFrames(), kSteps);
}

TEST_F(BridgeSpool, AFullSpoolDropsTheOldestFramesSaysSoAndTheRunExitsOne) {
  constexpr int kSteps = 8;
  const int port = VacantPort();
  const std::string output = dir_ + "/bridge.log";
  // 1 MiB holds three 256 x 256 frames (256 KiB of samples each, and tags).
  absl::StatusOr<ChildProcess> bridge = StartBridge(port, kSteps, output, {"--spool_mb", "1"});
  ASSERT_THAT(bridge, IsOk());
  // Three frames stay (one of them being sent); the other five are dropped.
  const auto drops = [&] {
    const std::string printed = testing::ReadFile(output);
    static const std::regex kFull("SPOOL FULL");
    return std::distance(std::sregex_iterator(printed.begin(), printed.end(), kFull),
                         std::sregex_iterator());
  };
  const absl::Time deadline = absl::Now() + absl::Seconds(60);
  while (drops() < kSteps - 3 && absl::Now() < deadline) absl::SleepFor(absl::Milliseconds(20));
  ASSERT_EQ(drops(), kSteps - 3) << testing::ReadFile(output);
  ASSERT_NO_FATAL_FAILURE(StartServer(port));
  EXPECT_EQ(ExitCode(bridge->Wait(absl::Seconds(60))), 1);
  const std::string printed = testing::ReadFile(output);
  EXPECT_THAT(printed, HasSubstr("SPOOL FULL (--spool-mb 1): dropped frame walk/"));
  EXPECT_THAT(printed, HasSubstr(", the oldest not sent"));
  const int64_t dropped = SummaryCount(printed, "dropped");
  const std::size_t acked = AckCounts(printed).size();
  std::printf("spool of 1 MiB, server down: %ld of %d frames dropped, %zu delivered\n",
              static_cast<long>(dropped), kSteps, acked);
  EXPECT_GT(dropped, 0);
  EXPECT_EQ(dropped + static_cast<int64_t>(acked), kSteps);
  EXPECT_THAT(printed, HasSubstr(absl::StrCat("LOST: ", dropped,
                                              " frame(s): 0 refused by the "
                                              "server, ",
                                              dropped, " dropped from the spool")));
  StopServer();
  EXPECT_EQ(StoredFrames(), static_cast<int64_t>(acked));
}

TEST_F(BridgeSpool, TheWalkingSystemsTriggerFromAnotherProcessTakesOneFramePerMove) {
  constexpr int kSteps = 3;
  ASSERT_NO_FATAL_FAILURE(StartServer());
  const std::string socket = dir_ + "/trigger.sock";
  const std::string output = dir_ + "/bridge.log";
  absl::StatusOr<ChildProcess> bridge =
      StartBridge(server_->port(), kSteps, output, {"--trigger_socket", socket, "--quiet"});
  ASSERT_THAT(bridge, IsOk());
  const absl::Time deadline = absl::Now() + absl::Seconds(30);
  while (!std::filesystem::exists(socket) && absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(10));
  }
  // No move, no frame.
  absl::SleepFor(absl::Milliseconds(300));
  EXPECT_THAT(testing::ReadFile(output), Not(HasSubstr("summary")));
  std::vector<std::string> answers;
  for (int move = 0; move <= kSteps; ++move) {
    absl::StatusOr<std::string> answer = bridge::SendMoveComplete(socket, absl::Seconds(30));
    ASSERT_THAT(answer, IsOk());
    answers.push_back(*answer);
  }
  EXPECT_EQ(answers[0], "acquired walk/1");
  EXPECT_EQ(answers[2], "acquired walk/3");
  EXPECT_EQ(answers[3], "error FAILED_PRECONDITION: the source has no more frames");
  ASSERT_EQ(ExitCode(bridge->Wait(absl::Seconds(60))), 0) << testing::ReadFile(output);
  const std::string printed = testing::ReadFile(output);
  EXPECT_THAT(printed, HasSubstr("summary: 3 frames, 3 acked (0 duplicates)"));
  EXPECT_THAT(printed, Not(HasSubstr("progress:")));  // --quiet
  EXPECT_THAT(printed, Not(HasSubstr("acked duplicate=")));
  EXPECT_FALSE(std::filesystem::exists(socket));
  StopServer();
}

}  // namespace
}  // namespace locus
