// Every Locus program's command line (program/command_line.h): --help and
// --version exit 0 with the program's own usage line and the project's
// version, and --flagfile is read and checked like the command line.

#include <signal.h>

#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"

namespace locus::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;
using ::testing::StartsWith;

struct Program {
  std::string name;
  std::string path;
  std::string own_flag;  // a flag of its own, for a bad value in a flag file
};

void WriteFileOrDie(const std::string& path, const std::string& content) {
  std::ofstream out(path);
  out << content;
  ASSERT_TRUE(out.good()) << path;
}

std::vector<Program> Programs() {
  return {{"locus-server", LOCUS_SERVER_PATH, "map_workers"},
          {"locus-bridge", LOCUS_BRIDGE_PATH, "steps"},
          {"locus-console", LOCUS_CONSOLE_PATH, "max_images"},
          {"locus-load", LOCUS_LOAD_PATH, "concurrency"},
          {"locus-planner", LOCUS_PLANNER_PATH, "advance_m"},
          {"locus-store", LOCUS_STORE_PATH, "log_level"},
          {"locus_ltm_eval", LOCUS_LTM_EVAL_PATH, "frames"},
          {"locus-scanner-emulator", LOCUS_EMULATOR_PATH, "rate_hz"},
          {"locus-calibrate", LOCUS_CALIBRATE_PATH, "positions"}};
}

class ProgramsCommandLine : public ::testing::Test {
 protected:
  void TearDown() override { KeepForALookIfFailed(dir_, log_, HasFailure()); }

  // Runs `program` with `args`: its exit code; its output (stdout and
  // stderr) in *output.
  int Run(const Program& program, const std::vector<std::string>& args, std::string* output) {
    const std::string log = absl::StrCat(dir_, "/", program.name, "-", runs_++, ".log");
    absl::StatusOr<int> code = RunProgram(program.path, args, log, absl::Seconds(30));
    *output = ReadFile(log);
    absl::StrAppend(&log_, "== ", program.name, "\n", *output);
    return code.ok() ? *code : -1;
  }

  std::string dir_ = MakeTempDir();
  std::string log_;
  int runs_ = 0;
};

TEST_F(ProgramsCommandLine, HelpExitsZeroWithTheProgramsOwnUsageLineAndNoSourcePaths) {
  for (const Program& program : Programs()) {
    std::string output;
    EXPECT_EQ(Run(program, {"--help"}, &output), 0) << program.name;
    EXPECT_THAT(output, StartsWith("Usage: " + program.name)) << program.name;
    EXPECT_THAT(output, HasSubstr("--" + program.own_flag)) << program.name;
    EXPECT_THAT(output, HasSubstr("--log_format")) << program.name;
    EXPECT_THAT(output, Not(HasSubstr(".cc"))) << program.name;
  }
}

TEST_F(ProgramsCommandLine, VersionPrintsTheProjectVersionAndTheGitRevision) {
  for (const Program& program : Programs()) {
    std::string output;
    EXPECT_EQ(Run(program, {"--version"}, &output), 0) << program.name;
    // "unknown" when built outside a git checkout (a source tarball).
    ASSERT_TRUE(absl::EndsWith(output, "\n")) << program.name;
    output.pop_back();  // one line
    EXPECT_THAT(output, MatchesRegex(absl::StrCat(program.name, " ", LOCUS_PROJECT_VERSION,
                                                  R"( \(git ([0-9a-f]{7,}(-dirty)?|unknown)\))")))
        << program.name;
  }
}

TEST_F(ProgramsCommandLine, AFlagFileIsCheckedLikeTheCommandLineNamingFileAndLine) {
  for (const Program& program : Programs()) {
    const std::string flagfile = absl::StrCat(dir_, "/", program.name, ".flags");
    WriteFileOrDie(flagfile, absl::StrCat("# comment\n\n--", program.own_flag, "=not-a-number\n"));
    std::string output;
    EXPECT_EQ(Run(program, {"--flagfile=" + flagfile}, &output), 2) << program.name;
    EXPECT_THAT(output, HasSubstr(absl::StrCat(flagfile, ":3: --", program.own_flag)))
        << program.name;
  }
}

TEST_F(ProgramsCommandLine, TheServerStartsFromAFlagFile) {
  const std::string flagfile = dir_ + "/server.flags";
  const std::string port_file = dir_ + "/port";
  WriteFileOrDie(flagfile, absl::StrCat("--listen=127.0.0.1:0\n--store=memory\n--port_file=",
                                        port_file, "\n--log_format=json\n"));
  absl::StatusOr<ChildProcess> server =
      ChildProcess::Start(LOCUS_SERVER_PATH, {"--flagfile=" + flagfile}, dir_ + "/server.log");
  ASSERT_TRUE(server.ok()) << server.status();
  absl::StatusOr<int> port = WaitForPortFile(port_file, absl::Seconds(30));
  ASSERT_TRUE(port.ok()) << port.status() << ReadFile(dir_ + "/server.log");
  EXPECT_GT(*port, 0);
  server->Signal(SIGTERM);
  EXPECT_EQ(server->Wait(absl::Seconds(20)).value_or(-1), 0);
  // --log_format=json from the file took effect: the log lines are JSON.
  for (absl::string_view line :
       absl::StrSplit(ReadFile(dir_ + "/server.log"), '\n', absl::SkipEmpty())) {
    if (absl::StartsWith(line, "locus-server listening on")) continue;  // stdout's banner
    EXPECT_THAT(std::string(line), StartsWith("{\"time\":")) << line;
  }
}

TEST_F(ProgramsCommandLine, TheEvaluationRunsFromAFlagFile) {
  const std::string flagfile = dir_ + "/eval.flags";
  WriteFileOrDie(flagfile, "--scenarios=terraces\n--noises_m=0\n--frames=6\n");
  std::string output;
  EXPECT_EQ(Run({"locus_ltm_eval", LOCUS_LTM_EVAL_PATH, ""}, {"--flagfile=" + flagfile}, &output),
            0);
  EXPECT_THAT(output, HasSubstr("Walk: 6 frames"));
  EXPECT_THAT(output, HasSubstr("scenario terraces"));
  EXPECT_THAT(output, Not(HasSubstr("scenario obstacle-course")));
}

}  // namespace
}  // namespace locus::testing
