// A flood of refused calls against the real locus-server process: its log
// keeps to the stated lines a second per code (program::LogRateLimit behind
// auth's call_refused and the call observer's rpc lines), still counts
// every refusal, and names no token.

#include <signal.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/auth/call_authorizer.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/server/auth_test_support.h"
#include "tests/support/status_matchers.h"

#ifndef LOCUS_SERVER_PATH
#error "LOCUS_SERVER_PATH must be defined"
#endif

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kLinesPerSecond = server::auth::CallAuthorizer::kRefusalLinesPerSecond;

// What the log says of one status code's refused calls.
struct RefusalLines {
  int64_t call_refused = 0;             // call_refused lines
  int64_t call_refused_suppressed = 0;  // the counts of call_refused_suppressed lines
  int64_t rpc = 0;                      // the call observer's rpc lines
  int64_t rpc_suppressed = 0;           // the counts of rpc_suppressed lines
};

// `key=value` of a text log line: the value up to the next space ("" if none).
std::string Field(const std::string& line, const std::string& key) {
  const std::size_t at = line.find(" " + key + "=");
  if (at == std::string::npos) return "";
  const std::size_t start = at + key.size() + 2;
  return line.substr(start, line.find(' ', start) - start);
}

// The refusal lines of a text log, by code.
std::map<std::string, RefusalLines> ReadRefusals(const std::string& log) {
  std::map<std::string, RefusalLines> by_code;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    constexpr char kProgram[] = " locus-server: ";
    const std::size_t at = line.find(kProgram);
    if (at == std::string::npos) continue;
    const std::size_t start = at + sizeof(kProgram) - 1;
    const std::string event = line.substr(start, line.find(' ', start) - start);
    const std::string code = Field(line, "code");
    if (code != "UNAUTHENTICATED" && code != "PERMISSION_DENIED") continue;
    RefusalLines& refusals = by_code[code];
    int64_t suppressed = 0;
    if (event == "call_refused") {
      ++refusals.call_refused;
    } else if (event == "rpc") {
      ++refusals.rpc;
    } else if (event == "call_refused_suppressed" || event == "rpc_suppressed") {
      EXPECT_TRUE(absl::SimpleAtoi(Field(line, "suppressed"), &suppressed)) << line;
      (event == "rpc_suppressed" ? refusals.rpc_suppressed : refusals.call_refused_suppressed) +=
          suppressed;
    }
  }
  return by_code;
}

// Sends `calls` GetStats calls with `token` (none when empty) from
// `threads` threads, a client each: how many ended with each code.
std::map<absl::StatusCode, int> SendCalls(const std::string& address, const std::string& token,
                                          int calls, int threads) {
  absl::Mutex mutex;
  std::map<absl::StatusCode, int> codes;
  std::vector<std::thread> senders;
  for (int t = 0; t < threads; ++t) {
    senders.emplace_back([&, t] {
      auto client = server::testing::ClientWithToken(address, token);
      for (int i = t; i < calls; i += threads) {
        const absl::StatusCode code = client->GetStats(absl::Seconds(30)).status().code();
        absl::MutexLock lock(&mutex);
        ++codes[code];
      }
    });
  }
  for (std::thread& sender : senders) sender.join();
  return codes;
}

TEST(RefusedCallLog, AFloodOfRefusedCallsLogsAtMostTheStatedLinesASecondAndCountsEveryOne) {
  const std::string dir = testing::MakeTempDir();
  const std::string token_file = dir + "/tokens";
  const std::string log_path = dir + "/server.log";
  const std::string robot = server::testing::NewToken();  // ingest only: GetStats needs read
  const std::string wrong = server::testing::NewToken();  // in no token file
  server::testing::WriteTokenFile(token_file, {{"robot", robot, "roles=ingest sources=A"}});
  absl::StatusOr<testing::ServerProcess> server = testing::ServerProcess::Start(
      LOCUS_SERVER_PATH, "memory", dir, log_path, {"--token_file", token_file});
  ASSERT_THAT(server, IsOk());

  // 2,000 calls without a token or with a wrong one, 500 with a token
  // whose role may not call GetStats.
  const absl::Time start = absl::Now();
  std::map<absl::StatusCode, int> codes = SendCalls(server->address(), "", 1000, 4);
  for (const auto& [code, n] : SendCalls(server->address(), wrong, 1000, 4)) codes[code] += n;
  for (const auto& [code, n] : SendCalls(server->address(), robot, 500, 4)) codes[code] += n;
  const double burst_s = absl::ToDoubleSeconds(absl::Now() - start);
  // What the last window held back is counted by the next line logged: one
  // more refused call of each code, in a window of its own.
  absl::SleepFor(absl::Milliseconds(1100));
  for (const std::string& token : {std::string(), robot}) {
    for (const auto& [code, n] : SendCalls(server->address(), token, 1, 1)) codes[code] += n;
  }
  const std::map<absl::StatusCode, int> expected = {{absl::StatusCode::kUnauthenticated, 2001},
                                                    {absl::StatusCode::kPermissionDenied, 501}};
  EXPECT_EQ(codes, expected);
  auto stopped = server->Stop();
  ASSERT_THAT(stopped, IsOk());
  EXPECT_EQ(*stopped, 0);

  // Every Admit falls inside the burst, and each window opens at least a
  // second after the one before: at most floor(burst) + 1 windows of
  // kLinesPerSecond lines, and the last call's line.
  const int64_t most_lines = kLinesPerSecond * (static_cast<int64_t>(std::floor(burst_s)) + 1) + 1;
  const std::string log = testing::ReadFile(log_path);
  const std::map<std::string, RefusalLines> refusals = ReadRefusals(log);
  for (const auto& [code, refused] :
       std::map<std::string, int64_t>{{"UNAUTHENTICATED", 2001}, {"PERMISSION_DENIED", 501}}) {
    SCOPED_TRACE(absl::StrCat(code, ", burst of ", burst_s, " s"));
    ASSERT_EQ(refusals.count(code), 1u);
    const RefusalLines& lines = refusals.at(code);
    std::cout << code << ": " << refused << " refused in a burst of " << burst_s
              << " s: " << lines.call_refused << " call_refused lines + "
              << lines.call_refused_suppressed << " suppressed; " << lines.rpc << " rpc lines + "
              << lines.rpc_suppressed << " suppressed (at most " << most_lines << " lines)\n";
    EXPECT_GT(lines.call_refused, 0);
    EXPECT_LE(lines.call_refused, most_lines);
    EXPECT_EQ(lines.call_refused + lines.call_refused_suppressed, refused);
    EXPECT_GT(lines.rpc, 0);
    EXPECT_LE(lines.rpc, most_lines);
    EXPECT_EQ(lines.rpc + lines.rpc_suppressed, refused);
  }
  for (const std::string& token : {robot, wrong}) EXPECT_THAT(log, Not(HasSubstr(token)));
  testing::KeepForALookIfFailed(dir, log_path, ::testing::Test::HasFailure());
}

}  // namespace
}  // namespace locus
