// A store whose writes fail, through the real programs: the test lowers the
// running locus-server's file-size limit (RLIMIT_FSIZE, as `prlimit
// --fsize=1` would) so that every write to its store's files fails with
// EFBIG ("File too large"), then lifts it. That needs no mount and no
// privilege (root is bound by the limit too), so, unlike the full-disk test,
// it runs everywhere. While writes fail: no frame is acked, health says
// NOT_SERVING, and the real locus-bridge prints the cause; a bridge out of
// tries exits 1 naming it. Once the limit is lifted the same server process
// takes frames again (RocksDB stopped the database on the failed log write;
// the store reopens it): health is SERVING again within the health poll,
// and a bridge with tries to spare delivers every frame. Nothing acked is
// lost: the server stops cleanly, `locus-store verify` finds the store
// healthy, and every acked frame is re-sent as a duplicate.

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/server/server_test_util.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;
using ::locus::testing::ServerProcess;
using ::testing::HasSubstr;
using ::testing::Not;

// Copies what the programs write into a FIFO to a file the test reads: the
// server's own output must not go to a regular file, or the file-size limit
// that fails its store would silence it too.
class FifoLog {
 public:
  FifoLog(std::string fifo, std::string file) : fifo_(std::move(fifo)), file_(std::move(file)) {
    if (::mkfifo(fifo_.c_str(), 0600) != 0) std::abort();
    copier_ = std::thread([this] {
      std::FILE* out = std::fopen(file_.c_str(), "ab");
      // One writer after another (each server started): reopened after
      // each has closed it, until the log is destroyed.
      while (!stopping_.load()) {
        const int in = ::open(fifo_.c_str(), O_RDONLY);  // until a writer opens it
        if (in < 0) break;
        char buffer[4096];
        for (ssize_t n; (n = ::read(in, buffer, sizeof(buffer))) > 0;) {
          std::fwrite(buffer, 1, static_cast<std::size_t>(n), out);
          std::fflush(out);
        }
        ::close(in);
      }
      std::fclose(out);
    });
  }
  // Waits until every writer has closed the FIFO.
  ~FifoLog() {
    stopping_ = true;
    // Wakes a copier waiting for a writer.
    const int unblock = ::open(fifo_.c_str(), O_WRONLY | O_NONBLOCK);
    if (unblock >= 0) ::close(unblock);
    copier_.join();
  }
  const std::string& fifo() const { return fifo_; }

 private:
  std::string fifo_;
  std::string file_;
  std::atomic<bool> stopping_{false};
  std::thread copier_;
};

// Sets the soft file-size limit of process `pid`, keeping its hard limit.
absl::Status SetFileSizeLimit(pid_t pid, rlim_t bytes) {
  struct rlimit old_limit;
  if (::prlimit(pid, RLIMIT_FSIZE, nullptr, &old_limit) != 0) {
    return absl::InternalError(absl::StrCat("prlimit: ", std::strerror(errno)));
  }
  struct rlimit limit = old_limit;
  limit.rlim_cur = std::min(bytes, old_limit.rlim_max);
  if (::prlimit(pid, RLIMIT_FSIZE, &limit, nullptr) != 0) {
    return absl::InternalError(absl::StrCat("prlimit: ", std::strerror(errno)));
  }
  return absl::OkStatus();
}

int Count(const std::string& text, const std::string& pattern) {
  const std::regex re(pattern);
  return static_cast<int>(
      std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}

class StoreWriteFailure : public ::testing::Test {
 protected:
  void SetUp() override {
    // A write past the limit also raises SIGXFSZ, which would kill the
    // server; ignored here, it stays ignored in the programs started.
    std::signal(SIGXFSZ, SIG_IGN);
    dir_ = testing::MakeTempDir();
    store_ = dir_ + "/store";
    log_ = dir_ + "/programs.log";
    fifo_log_.emplace(dir_ + "/server.fifo", log_);
  }
  void TearDown() override {
    server_.reset();
    fifo_log_.reset();
    testing::KeepForALookIfFailed(dir_, log_, HasFailure());
  }

  void StartServer(int port = 0) {
    absl::StatusOr<ServerProcess> server =
        ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + store_, dir_, fifo_log_->fifo(),
                             {"--map_workers", "1"}, port);
    ASSERT_THAT(server, IsOk());
    server_.emplace(*std::move(server));
    channel_ = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  }

  absl::StatusOr<ChildProcess> StartBridge(const std::string& source_id, int max_attempts,
                                           const std::string& output) {
    return ChildProcess::Start(LOCUS_BRIDGE_PATH,
                               {"--server", server_->address(), "--source", "sim", "--scenario",
                                "obstacle-course", "--steps", "4", "--seed", "5", "--source_id",
                                source_id, "--max_attempts", std::to_string(max_attempts)},
                               output);
  }

  // Runs a bridge to its end: its exit code; its output in `*output`.
  int RunBridge(const std::string& source_id, int max_attempts, std::string* output) {
    const std::string path = absl::StrCat(dir_, "/bridge-", source_id, "-", ++bridge_runs_, ".log");
    absl::StatusOr<ChildProcess> bridge = StartBridge(source_id, max_attempts, path);
    EXPECT_THAT(bridge, IsOk());
    if (!bridge.ok()) return -1;
    const absl::StatusOr<int> code = bridge->Wait(absl::Seconds(120));
    *output = testing::ReadFile(path);
    return code.ok() ? *code : -1;
  }

  std::optional<absl::Duration> AwaitHealth(const std::string& want, absl::Duration timeout) {
    const absl::Time start = absl::Now();
    while (absl::Now() - start < timeout) {
      if (server::testing::HealthCheck(channel_) == want) return absl::Now() - start;
      absl::SleepFor(absl::Milliseconds(20));
    }
    return std::nullopt;
  }

  std::string dir_;
  std::string store_;
  std::string log_;
  std::optional<FifoLog> fifo_log_;
  std::optional<ServerProcess> server_;
  std::shared_ptr<grpc::Channel> channel_;
  int bridge_runs_ = 0;
};

TEST_F(StoreWriteFailure, FramesAreNotAckedTheBridgeNamesTheCauseAndIngestResumesWithTheDisk) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  std::string output;
  ASSERT_EQ(RunBridge("before", 5, &output), 0) << output;
  ASSERT_NE(AwaitHealth("SERVING", absl::Seconds(5)), std::nullopt);

  // Every write of the server to a file now fails (EFBIG).
  ASSERT_THAT(SetFileSizeLimit(server_->pid(), 1), IsOk());
  EXPECT_EQ(RunBridge("during", 2, &output), 1) << output;
  std::printf("bridge out of tries while writes fail:\n%s", output.c_str());
  EXPECT_THAT(output, HasSubstr("0 acked"));
  EXPECT_THAT(output, Not(HasSubstr("acked duplicate")));
  EXPECT_THAT(output,
              HasSubstr("stopped: UNAVAILABLE: frame during/1 not delivered after 2 attempts"));
  EXPECT_THAT(output, HasSubstr("the store cannot write"));
  EXPECT_THAT(output, HasSubstr("File too large"));
  ASSERT_FALSE(server_->Wait(absl::ZeroDuration()).ok())
      << "the server exited on the failed write:\n"
      << testing::ReadFile(log_);
  EXPECT_NE(AwaitHealth("NOT_SERVING", absl::Seconds(2)), std::nullopt);

  // A bridge with tries to spare waits the outage out, saying why.
  const std::string patient_output = dir_ + "/bridge-patient.log";
  absl::StatusOr<ChildProcess> patient = StartBridge("patient", 30, patient_output);
  ASSERT_THAT(patient, IsOk());
  const absl::Time deadline = absl::Now() + absl::Seconds(30);
  while (Count(testing::ReadFile(patient_output), "not acked: .*; attempt") < 2 &&
         absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(50));
  }
  ASSERT_GE(Count(testing::ReadFile(patient_output), "not acked: .*; attempt"), 2)
      << testing::ReadFile(patient_output);
  EXPECT_EQ(server::testing::HealthCheck(channel_), "NOT_SERVING");
  EXPECT_THAT(testing::ReadFile(patient_output), HasSubstr("the store cannot write"));
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("NOT_SERVING until it can"));

  // The disk takes writes again: the same server process takes frames.
  ASSERT_THAT(SetFileSizeLimit(server_->pid(), RLIM_INFINITY), IsOk());
  const absl::Time freed = absl::Now();
  const std::optional<absl::Duration> serving = AwaitHealth("SERVING", absl::Seconds(5));
  ASSERT_NE(serving, std::nullopt) << testing::ReadFile(log_);
  std::printf("health SERVING %.0f ms after the disk takes writes again\n",
              absl::ToDoubleMilliseconds(*serving));
  const absl::StatusOr<int> patient_code = patient->Wait(absl::Seconds(60));
  const std::string patient_printed = testing::ReadFile(patient_output);
  std::printf("bridge riding the outage out (done %.1f s after it ended):\n%s",
              absl::ToDoubleSeconds(absl::Now() - freed), patient_printed.c_str());
  ASSERT_THAT(patient_code, IsOk());
  EXPECT_EQ(*patient_code, 0) << patient_printed;
  EXPECT_THAT(patient_printed, HasSubstr("4 acked (0 duplicates)"));
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("reopened after a failed write"));
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("the store writes again: SERVING"));
  ASSERT_EQ(RunBridge("after", 5, &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("4 acked (0 duplicates)"));

  // Nothing acked was lost: a clean stop, a healthy store, and after a
  // restart each acked frame is stored as it was sent.
  const absl::StatusOr<int> stopped = server_->Stop();
  ASSERT_THAT(stopped, IsOk());
  EXPECT_EQ(*stopped, 0);
  server_.reset();
  const std::string verify_log = dir_ + "/verify.log";
  const absl::StatusOr<int> verified =
      testing::RunProgram(LOCUS_STORE_PATH, {"verify", store_}, verify_log, absl::Seconds(60));
  ASSERT_THAT(verified, IsOk());
  EXPECT_EQ(*verified, 0) << testing::ReadFile(verify_log);
  ASSERT_NO_FATAL_FAILURE(StartServer());
  EXPECT_NE(AwaitHealth("SERVING", absl::Seconds(5)), std::nullopt);
  for (const char* source : {"before", "patient", "after"}) {
    EXPECT_EQ(RunBridge(source, 5, &output), 0) << output;
    EXPECT_THAT(output, HasSubstr("4 acked (4 duplicates)")) << source;
  }
}

}  // namespace
}  // namespace locus
