// The bridge's progress display on a terminal, through the real programs:
// locus-bridge runs under a pseudo-terminal (forkpty; stdout and stderr both
// the terminal, as when an operator starts it by hand) and streams a
// simulated walk into the real locus-server. What it wrote is played on a
// small screen model (carriage return, erase line, newline) to see what the
// operator sees: one display line redrawn in place with every count and the
// rate, the per-frame lines above it whole, no periodic log lines; and with
// --quiet no display and no frame lines, only the summary.

#include <pty.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::ServerProcess;
using ::testing::HasSubstr;
using ::testing::Not;

struct TerminalRun {
  std::string bytes;  // all the program wrote to the terminal
  int exit_code = -1;
};

// Runs `program` with `args` on a new pseudo-terminal `columns` wide until
// it exits (at most 120 s).
TerminalRun RunOnTerminal(const std::string& program, const std::vector<std::string>& args,
                          int columns) {
  winsize size{};
  size.ws_row = 40;
  size.ws_col = static_cast<unsigned short>(columns);
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, &size);
  if (pid < 0) {
    ADD_FAILURE() << "forkpty: " << std::strerror(errno);
    return {};
  }
  if (pid == 0) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  TerminalRun run;
  char buffer[4096];
  while (true) {
    const ssize_t n = read(master, buffer, sizeof buffer);
    if (n > 0) {
      run.bytes.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EIO: the child closed its side (it exited)
  }
  close(master);
  int status = 0;
  waitpid(pid, &status, 0);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return run;
}

// The lines a terminal shows for `bytes`: "\r" returns to the line's start,
// ESC [ K erases from the cursor to the line's end, "\n" starts a new line;
// other characters overwrite at the cursor.
std::vector<std::string> Screen(const std::string& bytes) {
  std::vector<std::string> lines(1);
  std::size_t column = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    const char c = bytes[i];
    std::string& line = lines.back();
    if (c == '\r') {
      column = 0;
    } else if (c == '\n') {
      lines.emplace_back();
      column = 0;
    } else if (c == '\x1b' && bytes.compare(i, 3, "\x1b[K") == 0) {
      line.resize(std::min(line.size(), column));
      i += 2;
    } else {
      if (column < line.size()) {
        line[column] = c;
      } else {
        line.push_back(c);
      }
      ++column;
    }
  }
  return lines;
}

int Count(const std::string& text, const std::string& what) {
  int count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++count;
  }
  return count;
}

class BridgeTerminal : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/server.log";
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(LOCUS_SERVER_PATH, "memory", dir_, log_);
    ASSERT_THAT(server, IsOk());
    server_.emplace(*std::move(server));
  }
  void TearDown() override {
    if (server_.has_value()) {
      EXPECT_THAT(server_->Stop(), IsOk());
    }
    testing::KeepForALookIfFailed(dir_, log_, HasFailure());
  }

  // A 12-step walk at 4 moves a second (3 s: about six redraws), progress
  // log lines asked for every 0.2 s (a terminal must not get them).
  std::vector<std::string> WalkArgs(const std::string& source_id, int steps) const {
    return {"--server",
            server_->address(),
            "--source",
            "sim",
            "--scenario",
            "field",
            "--steps",
            absl::StrCat(steps),
            "--rate_hz",
            "4",
            "--source_id",
            source_id,
            "--progress_interval_s",
            "0.2"};
  }

  std::string dir_, log_;
  std::optional<ServerProcess> server_;
};

TEST_F(BridgeTerminal, OneDisplayLineRedrawnInPlaceWithEveryCountAndTheRate) {
  const TerminalRun run = RunOnTerminal(LOCUS_BRIDGE_PATH, WalkArgs("tty", 12), 100);
  ASSERT_EQ(run.exit_code, 0) << run.bytes;
  const std::vector<std::string> screen = Screen(run.bytes);
  std::printf("the terminal shows:\n%s\n", absl::StrJoin(screen, "\n").c_str());

  // Redrawn in place: each update returns to the line's start and erases it.
  const int redraws = Count(run.bytes, "\r\x1b[Kacquired ");
  std::printf("%d redraws of the display\n", redraws);
  EXPECT_GE(redraws, 4);
  EXPECT_THAT(run.bytes, Not(HasSubstr("progress:")));  // no periodic log lines

  // What stays on screen: the twelve frame lines whole, one display line
  // with the end state, then the summary.
  static const std::regex kDisplay(
      R"(acquired (\d+) \| sent (\d+) \| acked (\d+) \| spooled (\d+) \| dropped (\d+) \| )"
      R"(\d+\.\d frames/s)");
  int frames = 0, displays = 0;
  for (const std::string& line : screen) {
    const bool frame = absl::StrContains(line, "frame tty/");
    const bool display =
        absl::StartsWith(line, "acquired ") || (frame && absl::StrContains(line, "frames/s"));
    EXPECT_FALSE(frame && display) << "a frame line run into the display: \"" << line << "\"";
    if (frame) {
      EXPECT_TRUE(std::regex_match(line, std::regex(R"(frame tty/\d+ acked duplicate=false )"
                                                    R"(attempts=1)")))
          << line;
      ++frames;
    }
    if (display) {
      ++displays;
      std::smatch counts;
      ASSERT_TRUE(std::regex_match(line, counts, kDisplay)) << line;
      EXPECT_EQ(counts[1], "12");
      EXPECT_EQ(counts[2], "12");
      EXPECT_EQ(counts[3], "12");
      EXPECT_EQ(counts[4], "0");
      EXPECT_EQ(counts[5], "0");
    }
  }
  EXPECT_EQ(frames, 12);
  EXPECT_EQ(displays, 1);
  EXPECT_THAT(absl::StrJoin(screen, "\n"), HasSubstr("\nsummary: 12 frames, 12 acked"));
}

TEST_F(BridgeTerminal, TheDisplayIsCutToTheTerminalsWidthSoItNeverWraps) {
  constexpr int kColumns = 40;
  std::vector<std::string> args = WalkArgs("narrow", 3);
  const TerminalRun run = RunOnTerminal(LOCUS_BRIDGE_PATH, args, kColumns);
  ASSERT_EQ(run.exit_code, 0) << run.bytes;
  int displays = 0;
  std::size_t at = 0;
  while ((at = run.bytes.find("\r\x1b[Kacquired ", at)) != std::string::npos) {
    at += 4;
    const std::size_t end = run.bytes.find_first_of("\r\n", at);
    const std::string drawn = run.bytes.substr(at, end - at);
    EXPECT_LT(drawn.size(), static_cast<std::size_t>(kColumns)) << drawn;
    ++displays;
  }
  EXPECT_GE(displays, 1);
}

TEST_F(BridgeTerminal, QuietShowsNoDisplayAndNoFrameLinesOnlyTheSummary) {
  std::vector<std::string> args = WalkArgs("quiet", 6);
  args.push_back("--quiet");
  const TerminalRun run = RunOnTerminal(LOCUS_BRIDGE_PATH, args, 100);
  ASSERT_EQ(run.exit_code, 0) << run.bytes;
  std::printf("with --quiet the terminal shows:\n%s\n", run.bytes.c_str());
  EXPECT_THAT(run.bytes, Not(HasSubstr("acquired 6 |")));
  EXPECT_THAT(run.bytes, Not(HasSubstr("\x1b[K")));
  EXPECT_THAT(run.bytes, Not(HasSubstr("frame quiet/")));
  EXPECT_THAT(run.bytes, Not(HasSubstr("progress:")));
  EXPECT_THAT(run.bytes, HasSubstr("summary: 6 frames, 6 acked"));
  // Beside the summary, only what the bridge says once at its start.
  for (const std::string& line : Screen(run.bytes)) {
    if (line.empty() || absl::StartsWith(line, "summary: ")) continue;
    EXPECT_TRUE(absl::StartsWith(line, "locus-bridge: calibration: ")) << line;
  }
}

}  // namespace
}  // namespace locus
