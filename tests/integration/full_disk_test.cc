// The real locus-server process over a RocksDB store on a small tmpfs the
// test fills to the last byte: frames it cannot store are refused (never
// acked OK), health says NOT_SERVING while the store cannot write, and once
// space is freed health and ingest come back within a second or so. Every
// frame acked OK is still stored after a restart.
//
// Mounting a tmpfs needs CAP_SYS_ADMIN (root in the container CI uses);
// without it the test is skipped, saying so.

#include <signal.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "tests/integration/child_process.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;

// Room for the store (its log preallocates up to 32 MiB) and the 64 MiB it
// keeps free, with some to fill.
constexpr char kDiskSize[] = "size=160m";

class FullDiskTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/server.log";
    disk_ = dir_ + "/disk";
    std::filesystem::create_directories(disk_);
    if (::mount("tmpfs", disk_.c_str(), "tmpfs", 0, kDiskSize) != 0) {
      GTEST_SKIP() << "cannot mount a tmpfs on " << disk_ << ": " << std::strerror(errno)
                   << " (needs CAP_SYS_ADMIN, which a default docker run lacks); "
                   << "store_write_failure_test covers failing writes without a mount";
    }
    mounted_ = true;
  }
  void TearDown() override {
    server_.reset();
    if (HasFailure()) std::printf("server output:\n%s\n", testing::ReadFile(log_).c_str());
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
    std::filesystem::remove_all(dir_);
  }

  // Starts locus-server on 127.0.0.1:0 over the store on the tmpfs.
  std::shared_ptr<grpc::Channel> StartServer() {
    const std::string port_file = absl::StrCat(dir_, "/port", ++starts_);
    auto server =
        ChildProcess::Start(LOCUS_SERVER_PATH,
                            {"--listen", "127.0.0.1:0", "--store", "rocksdb:" + disk_ + "/store",
                             "--port_file", port_file, "--map_workers", "1"},
                            log_);
    EXPECT_THAT(server, IsOk());
    if (!server.ok()) return nullptr;
    server_.emplace(std::move(*server));
    auto port = testing::WaitForPortFile(port_file, absl::Seconds(30));
    EXPECT_THAT(port, IsOk());
    if (!port.ok()) return nullptr;
    grpc::ChannelArguments args;
    args.SetMaxSendMessageSize(64 << 20);
    return grpc::CreateCustomChannel(absl::StrCat("127.0.0.1:", *port),
                                     grpc::InsecureChannelCredentials(), args);
  }

  void StopServer() {
    server_->Signal(SIGTERM);
    auto code = server_->Wait(absl::Seconds(20));
    ASSERT_THAT(code, IsOk());
    EXPECT_EQ(*code, 0);
    server_.reset();
  }

  // Writes a file on the tmpfs until it is full.
  void FillDisk() {
    std::FILE* file = std::fopen(filler().c_str(), "wb");
    ASSERT_NE(file, nullptr);
    const std::vector<char> block(64 * 1024, 'x');
    while (std::fwrite(block.data(), 1, block.size(), file) == block.size()) {
    }
    std::fclose(file);
    // Whatever a partial block left free goes too.
    file = std::fopen((filler() + "2").c_str(), "wb");
    if (file != nullptr) {
      while (std::fputc('x', file) != EOF) {
      }
      std::fclose(file);
    }
  }
  void FreeDisk() {
    std::filesystem::remove(filler());
    std::filesystem::remove(filler() + "2");
  }
  std::string filler() const { return disk_ + "/filler"; }

  // A 256 x 256 frame (a ~500 KB record).
  static v1::Frame Frame(uint64_t frame_id) {
    const int64_t acquired_ns = 1'000'000'000LL * static_cast<int64_t>(frame_id);
    return server::testing::MakePlaneFrameProto(
        {.frame_id = frame_id, .acquired_ns = acquired_ns, .rows = 256, .cols = 256});
  }

  static v1::FrameAck SendOne(const std::shared_ptr<grpc::Channel>& channel, uint64_t frame_id) {
    auto stub = v1::TerrainMapService::NewStub(channel);
    const server::testing::StreamResult result =
        server::testing::StreamAll(*stub, {Frame(frame_id)});
    EXPECT_TRUE(result.status.ok()) << result.status.error_message();
    EXPECT_EQ(result.acks.size(), 1u);
    return result.acks.empty() ? v1::FrameAck() : result.acks.front();
  }

  // Polls the health check until it answers `want`; the time it took, or
  // nullopt after `timeout`.
  static std::optional<absl::Duration> AwaitHealth(const std::shared_ptr<grpc::Channel>& channel,
                                                   const std::string& want,
                                                   absl::Duration timeout) {
    const absl::Time start = absl::Now();
    while (absl::Now() - start < timeout) {
      if (server::testing::HealthCheck(channel) == want) return absl::Now() - start;
      absl::SleepFor(absl::Milliseconds(20));
    }
    return std::nullopt;
  }

  std::string dir_;
  std::string log_;
  std::string disk_;
  bool mounted_ = false;
  int starts_ = 0;
  std::optional<ChildProcess> server_;
};

TEST_F(FullDiskTest, AFullStoreRefusesFramesSaysNotServingAndRecoversPromptly) {
  std::shared_ptr<grpc::Channel> channel = StartServer();
  ASSERT_NE(channel, nullptr);
  ASSERT_EQ(SendOne(channel, 1).status().code(), 0);
  ASSERT_EQ(server::testing::HealthCheck(channel), "SERVING");
  std::vector<uint64_t> acked_ok = {1};

  FillDisk();
  // Space the store set aside beforehand (its log file) may take a few more
  // frames; beyond it every frame is refused.
  uint64_t next_id = 2;
  v1::FrameAck refused;
  for (; next_id < 80; ++next_id) {
    const v1::FrameAck ack = SendOne(channel, next_id);
    if (ack.status().code() != 0) {
      refused = ack;
      break;
    }
    acked_ok.push_back(next_id);
  }
  ASSERT_NE(refused.status().code(), 0) << "the store never ran out of space";
  std::printf("full disk: %zu frames acked before the first refusal: %d %s\n", acked_ok.size(),
              refused.status().code(), refused.status().message().c_str());
  EXPECT_TRUE(refused.status().code() == grpc::StatusCode::RESOURCE_EXHAUSTED ||
              refused.status().code() == grpc::StatusCode::UNAVAILABLE)
      << refused.status().code();
  EXPECT_NE(AwaitHealth(channel, "NOT_SERVING", absl::Seconds(2)), std::nullopt);
  // Still full: still refused, still NOT_SERVING.
  EXPECT_NE(SendOne(channel, ++next_id).status().code(), 0);
  EXPECT_EQ(server::testing::HealthCheck(channel), "NOT_SERVING");

  FreeDisk();
  const std::optional<absl::Duration> back = AwaitHealth(channel, "SERVING", absl::Seconds(10));
  ASSERT_NE(back, std::nullopt) << "health never came back; free: "
                                << std::filesystem::space(disk_).available << " bytes";
  std::printf("full disk: SERVING %.0f ms after space was freed\n",
              absl::ToDoubleMilliseconds(*back));
  EXPECT_LE(*back, absl::Milliseconds(1500));
  const absl::Time resumed = absl::Now();
  const v1::FrameAck after = SendOne(channel, ++next_id);
  EXPECT_EQ(after.status().code(), 0) << after.status().message();
  EXPECT_LE(absl::Now() - resumed, absl::Seconds(1));
  acked_ok.push_back(next_id);

  // Every frame acked OK survived: re-sent after a restart, each is a
  // duplicate of what is stored.
  StopServer();
  channel = StartServer();
  ASSERT_NE(channel, nullptr);
  for (const uint64_t id : acked_ok) {
    const v1::FrameAck ack = SendOne(channel, id);
    EXPECT_EQ(ack.status().code(), 0) << id << ": " << ack.status().message();
    EXPECT_TRUE(ack.duplicate()) << id;
  }
}

}  // namespace
}  // namespace locus
