// The programs' log for machines (--log_format=json, program/logging.h):
// the real locus-bridge, riding out a server that is not up yet, writes
// only JSON lines on stderr (its own events and gRPC's) while its stdout
// keeps the frames' lines and the summary; the client programs' failures
// are one JSON event each.

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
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

constexpr int kSteps = 6;

std::string StringField(const google::protobuf::Struct& line, const std::string& key) {
  const auto it = line.fields().find(key);
  return it == line.fields().end() ? "" : it->second.string_value();
}

// `program`'s events in `log`, each line checked to be a JSON object with
// time, level, program and event; their event names.
std::vector<std::string> JsonEvents(const std::string& log, const std::string& program) {
  std::vector<std::string> events;
  for (absl::string_view line : absl::StrSplit(log, '\n', absl::SkipEmpty())) {
    google::protobuf::Struct parsed;
    if (!google::protobuf::util::JsonStringToMessage(std::string(line), &parsed).ok()) {
      ADD_FAILURE() << "not JSON: " << line;
      continue;
    }
    for (const char* key : {"time", "level", "event"}) {
      EXPECT_FALSE(StringField(parsed, key).empty()) << key << " missing: " << line;
    }
    EXPECT_EQ(StringField(parsed, "program"), program) << line;
    events.push_back(StringField(parsed, "event"));
  }
  return events;
}

// Starts `program` with stdout appended to `stdout_path` and stderr to
// `stderr_path` (ChildProcess joins them; a shell parts them).
absl::StatusOr<ChildProcess> StartApart(const std::string& program,
                                        const std::vector<std::string>& args,
                                        const std::string& stdout_path,
                                        const std::string& stderr_path) {
  std::vector<std::string> shell_args = {"-c", "exec \"$@\" 2>> \"$0\"", stderr_path, program};
  shell_args.insert(shell_args.end(), args.begin(), args.end());
  return ChildProcess::Start("/bin/sh", shell_args, stdout_path);
}

class ProgramsJsonLog : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/server.log";
  }
  void TearDown() override {
    const std::string logs = absl::StrCat(testing::ReadFile(log_), "--- stdout\n",
                                          testing::ReadFile(dir_ + "/stdout.log"), "--- stderr\n",
                                          testing::ReadFile(dir_ + "/stderr.log"));
    testing::KeepForALookIfFailed(dir_, logs, HasFailure());
  }

  void StartServer(int port = 0) {
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(LOCUS_SERVER_PATH, "memory", dir_, log_, {}, port);
    ASSERT_THAT(server, IsOk());
    server_.emplace(*std::move(server));
  }
  // A port where no server listens (one was there and stopped).
  int VacantPort() {
    StartServer();
    const int port = server_->port();
    EXPECT_THAT(server_->Stop(), IsOk());
    server_.reset();
    return port;
  }

  std::string dir_;
  std::string log_;
  std::optional<ServerProcess> server_;
};

TEST_F(ProgramsJsonLog, TheBridgesStderrIsJsonLinesAndItsStdoutTheFrames) {
  const int port = VacantPort();
  const std::string out = dir_ + "/stdout.log";
  const std::string err = dir_ + "/stderr.log";
  absl::StatusOr<ChildProcess> bridge = StartApart(LOCUS_BRIDGE_PATH,
                                                   {"--log_format=json",
                                                    "--server",
                                                    absl::StrCat("127.0.0.1:", port),
                                                    "--source",
                                                    "sim",
                                                    "--scenario",
                                                    "obstacle-course",
                                                    "--steps",
                                                    std::to_string(kSteps),
                                                    "--seed",
                                                    "4",
                                                    "--source_id",
                                                    "walk",
                                                    "--rate_hz",
                                                    "10",
                                                    "--spool",
                                                    dir_ + "/spool",
                                                    "--connect_timeout_s",
                                                    "0.5",
                                                    "--progress_interval_s",
                                                    "0.1"},
                                                   out, err);
  ASSERT_THAT(bridge, IsOk());
  // Down at first: the bridge says so and spools; then the server comes.
  const absl::Time deadline = absl::Now() + absl::Seconds(30);
  while (!absl::StrContains(testing::ReadFile(err), "server_unreachable") &&
         absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(20));
  }
  ASSERT_NO_FATAL_FAILURE(StartServer(port));
  const absl::StatusOr<int> code = bridge->Wait(absl::Seconds(60));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 0);
  EXPECT_THAT(server_->Stop(), IsOk());
  server_.reset();

  const std::vector<std::string> events = JsonEvents(testing::ReadFile(err), "locus-bridge");
  const std::set<std::string> kinds(events.begin(), events.end());
  EXPECT_TRUE(kinds.contains("server_unreachable")) << testing::ReadFile(err);
  EXPECT_TRUE(kinds.contains("progress")) << testing::ReadFile(err);
  // stdout is the run's data, as without the flag: a line per frame and the
  // summary, no log line.
  const std::string printed = testing::ReadFile(out);
  for (int frame = 1; frame <= kSteps; ++frame) {
    EXPECT_THAT(printed, HasSubstr(absl::StrCat("frame walk/", frame, " acked duplicate=false")));
  }
  EXPECT_THAT(printed, HasSubstr(absl::StrCat("summary: ", kSteps, " frames, ", kSteps, " acked")));
  EXPECT_THAT(printed, Not(HasSubstr("{\"time\":")));
}

TEST_F(ProgramsJsonLog, AClientProgramsFailureIsOneJsonEvent) {
  const std::string server = absl::StrCat("127.0.0.1:", VacantPort());
  struct Run {
    std::string name;
    std::string path;
    std::vector<std::string> args;
  };
  const std::vector<Run> runs = {
      {"locus-console", LOCUS_CONSOLE_PATH, {"stats", "--server", server, "--interval-s", "0"}},
      {"locus-load", LOCUS_LOAD_PATH, {"--server", server, "--requests", "1", "--wait_s", "0.5"}},
      {"locus-planner",
       LOCUS_PLANNER_PATH,
       {"--server", server, "--advance_m", "0.5", "--wait_s", "0.5"}},
      {"locus-store", LOCUS_STORE_PATH, {"verify", dir_ + "/no-such-store"}},
  };
  for (const Run& run : runs) {
    const std::string out = absl::StrCat(dir_, "/", run.name, ".out");
    const std::string err = absl::StrCat(dir_, "/", run.name, ".err");
    std::vector<std::string> args = run.args;
    args.push_back("--log_format=json");
    absl::StatusOr<ChildProcess> child = StartApart(run.path, args, out, err);
    ASSERT_THAT(child, IsOk());
    const absl::StatusOr<int> code = child->Wait(absl::Seconds(30));
    ASSERT_THAT(code, IsOk()) << run.name;
    EXPECT_EQ(*code, 1) << run.name << ": " << testing::ReadFile(err);
    const std::string logged = testing::ReadFile(err);
    const std::vector<std::string> events = JsonEvents(logged, run.name);
    EXPECT_THAT(events, ::testing::Contains("failed")) << run.name << ": " << logged;
    EXPECT_THAT(testing::ReadFile(out), Not(HasSubstr("{\"time\":"))) << run.name;
  }
}

// A command-line mistake after --log_format=json is a JSON event too, also
// when it is found while the command line is read, before the log is set up.
TEST_F(ProgramsJsonLog, AnUnknownFlagOrBadValueAfterLogFormatJsonIsOneJsonUsageError) {
  struct Run {
    std::string name;
    std::string path;
    std::vector<std::string> args;
  };
  const std::vector<Run> runs = {
      {"locus-server", LOCUS_SERVER_PATH, {"--log_format=json", "--no_such_flag=1"}},
      {"locus-server", LOCUS_SERVER_PATH, {"--log_format=json", "--ingest_workers=many"}},
      {"locus-bridge", LOCUS_BRIDGE_PATH, {"--log_format=json", "--no-such-flag"}},
      {"locus-console", LOCUS_CONSOLE_PATH, {"stats", "--log_format=json", "--no_such_flag"}},
  };
  for (const Run& run : runs) {
    const std::string out = absl::StrCat(dir_, "/", run.name, ".out");
    const std::string err = absl::StrCat(dir_, "/", run.name, ".err");
    std::filesystem::remove(err);
    absl::StatusOr<ChildProcess> child = StartApart(run.path, run.args, out, err);
    ASSERT_THAT(child, IsOk());
    const absl::StatusOr<int> code = child->Wait(absl::Seconds(30));
    ASSERT_THAT(code, IsOk()) << run.name;
    const std::string logged = testing::ReadFile(err);
    EXPECT_EQ(*code, 2) << run.name << ": " << logged;
    EXPECT_THAT(JsonEvents(logged, run.name), ::testing::ElementsAre("usage_error"))
        << run.name << " " << run.args.back() << ": " << logged;
    EXPECT_THAT(logged, HasSubstr(run.args.back().substr(0, run.args.back().find('='))))
        << "names the flag: " << logged;
  }
}

}  // namespace
}  // namespace locus
