// The device source through the real programs: locus-scanner-emulator
// serves the simulator's walk as raw frames over TCP, locus-bridge --source
// device reads them with the TCP driver and streams them to locus-server.
// The stored samples equal what the emulator served, bit for bit; a
// connection the emulator cuts mid-frame costs that frame alone.

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/device/raw_scan_format.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"
#include "storage/frame_store.h"
#include "tests/integration/bridge_sources_fixture.h"

namespace locus::testing {
namespace {

using ::testing::HasSubstr;

constexpr uint64_t kSeed = 3;
constexpr int kFramesServed = 21;
constexpr uint64_t kCutFrame = 5;

// A loopback port that was free a moment ago (bound, then released).
int UnusedLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(addr);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length);
  ::close(fd);
  return ntohs(addr.sin_port);
}

TEST_F(BridgeSourcesTest, ScannerFramesOverTcpArriveBitIdenticalAndACutConnectionCostsOneFrame) {
  const std::string server = StartServer("store");
  ASSERT_FALSE(server.empty());
  // 256 x 256 frames with six legs: 262,488 bytes each. The cut comes 1,000
  // bytes into frame 5.
  const int64_t frame_bytes = device::kFixedHeaderBytes + 6 * device::kLegBytes + 4 * 256 * 256;
  const std::string port_file = dir_ + "/emulator.port";
  absl::StatusOr<ChildProcess> emulator = ChildProcess::Start(
      LOCUS_EMULATOR_PATH,
      {"--listen", "127.0.0.1:0", "--port_file", port_file, "--scenario", "obstacle-course",
       "--seed", absl::StrCat(kSeed), "--noise_m", "0.02", "--frames", absl::StrCat(kFramesServed),
       "--rate_hz", "0", "--cut_after_bytes", absl::StrCat((kCutFrame - 1) * frame_bytes + 1000)},
      log_);
  ASSERT_THAT(emulator, IsOk());
  absl::StatusOr<int> port = WaitForPortFile(port_file, absl::Seconds(30));
  ASSERT_THAT(port, IsOk());

  ASSERT_EQ(RunBridge(server, {"--source", "device", "--device", absl::StrCat("127.0.0.1:", *port),
                               "--max-frames", "20", "--source-id", "scanner-1"}),
            0);
  absl::StatusOr<int> emulator_code = emulator->Wait(absl::Seconds(30));
  ASSERT_THAT(emulator_code, IsOk());
  EXPECT_EQ(*emulator_code, 0);
  const std::string printed = ReadFile(log_);
  EXPECT_THAT(printed, HasSubstr("cut the connection after"));
  EXPECT_THAT(printed, HasSubstr("after 1000 bytes of a frame; the partial frame is dropped; "
                                 "reconnecting in"));
  EXPECT_EQ(FramesStored(server), 20);
  StopServer("store");

  // The emulator's frames, made again: the walk is a function of its seed.
  absl::StatusOr<std::unique_ptr<storage::FrameStore>> store =
      storage::OpenFrameStore("rocksdb:" + dir_ + "/store", {});
  ASSERT_THAT(store, IsOk());
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, kSeed);
  int compared = 0;
  for (uint64_t id = 1; id <= kFramesServed; ++id) {
    const core::RangeFrame served = walk.NextFrame();
    absl::StatusOr<core::PreprocessedFrame> stored = (*store)->Get({"scanner-1", id});
    if (id == kCutFrame) {
      EXPECT_THAT(stored, StatusIs(absl::StatusCode::kNotFound));
      continue;
    }
    ASSERT_THAT(stored, IsOk()) << "frame " << id;
    EXPECT_EQ(stored->frame.range_counts, served.range_counts) << "frame " << id;
    EXPECT_EQ(stored->frame.reflectance, served.reflectance) << "frame " << id;
    EXPECT_EQ(stored->frame.acquired_ns, served.acquired_ns);
    EXPECT_TRUE(stored->frame.robot.body_in_world.isApprox(served.robot.body_in_world, 1e-9));
    EXPECT_TRUE(stored->frame.sensor_in_world.isApprox(served.sensor_in_world, 1e-9));
    ++compared;
  }
  EXPECT_EQ(compared, 20);
  absl::StatusOr<std::vector<storage::FrameInfo>> listed = (*store)->List();
  ASSERT_THAT(listed, IsOk());
  EXPECT_EQ(listed->size(), 20u);
}

TEST_F(BridgeSourcesTest, DeviceSourceWithoutAScannerGivesUpNamingIt) {
  const std::string server = StartServer("store");
  ASSERT_FALSE(server.empty());
  const std::string nobody = absl::StrCat("127.0.0.1:", UnusedLoopbackPort());
  EXPECT_EQ(
      RunBridge(server, {"--source", "device", "--device", nobody, "--device-timeout-s", "0.5"}),
      1);
  EXPECT_THAT(ReadFile(log_), HasSubstr("no whole frame from the scanner at " + nobody));
  EXPECT_EQ(RunBridge(server, {"--source", "device"}), 2);
  EXPECT_THAT(ReadFile(log_), HasSubstr("--device: required"));
}

}  // namespace
}  // namespace locus::testing
