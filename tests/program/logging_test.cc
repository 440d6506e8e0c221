#include "program/logging.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace locus::program {
namespace {

TEST(LogFormat, JsonMembersEscapeTextSoOneEventStaysOneLine) {
  const std::string json = FormatLogEvent(LogFormat::kJson, "rpc",
                                          {{"request_id", "ab12"},
                                           {"message", "bad \"field\"\nnext\\line\x01"},
                                           {"frames", 3},
                                           {"ms", 2.5},
                                           {"ok", true},
                                           {"size", uint64_t{18446744073709551615u}}});
  EXPECT_EQ(json,
            R"("event":"rpc","request_id":"ab12","message":"bad \"field\"\nnext\\line\u0001",)"
            R"("frames":3,"ms":2.5,"ok":true,"size":18446744073709551615)");
}

TEST(LogFormat, TextQuotesValuesThatWouldSplitTheLine) {
  EXPECT_EQ(FormatLogEvent(LogFormat::kText, "store_opened",
                           {{"store", "rocksdb:/var/lib/locus"},
                            {"frames", 600},
                            {"message", "two words"},
                            {"empty", ""}}),
            R"(store_opened store=rocksdb:/var/lib/locus frames=600 message="two words" empty="")");
}

TEST(LogFormat, NonFiniteNumbersAreJsonNull) {
  EXPECT_EQ(FormatLogEvent(LogFormat::kJson, "e", {{"x", 1.0 / 0.0}}), R"("event":"e","x":null)");
}

// gRPC's threads log until the process is gone, also while exit() runs the
// static destructors (spdlog's registry among them). A program whose gRPC
// thread logged during its exit crashed with SIGSEGV in the logger now and
// then; a child that logs from a thread all through exit() must exit 0.
TEST(Logging, AThreadMayLogWhileTheProcessExits) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      const int null_fd = open("/dev/null", O_WRONLY);
      if (null_fd < 0 || dup2(null_fd, STDERR_FILENO) < 0) std::_Exit(3);
      InitLogging("locus-test", LogFormat::kText, LogLevel::kInfo);
      std::atomic<bool> started{false};
      std::thread([&started] {
        for (;;) {
          Log(LogLevel::kInfo, "still_here", {{"attempt", 1}});
          started.store(true);
        }
      }).detach();
      while (!started.load()) {
      }
      std::exit(0);
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status)) << "attempt " << attempt << ": killed by signal "
                                   << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }
}

}  // namespace
}  // namespace locus::program
