// Keepalive on a long-lived call, through the real locus-server process and
// the real client library: a watch that carries no map for a while keeps
// its connection (the server accepts the client's pings), and a server that
// stops answering is noticed (the watch fails UNAVAILABLE instead of
// waiting forever).

#include <signal.h>

#include <filesystem>
#include <memory>
#include <string>

#include "absl/time/time.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::ServerProcess;
using ::locus::testing::StatusIs;

class WatchKeepalive : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    auto server = ServerProcess::Start(LOCUS_SERVER_PATH, "memory", dir_, dir_ + "/server.log");
    ASSERT_THAT(server, IsOk());
    server_.emplace(std::move(*server));
  }
  void TearDown() override {
    server_.reset();
    std::filesystem::remove_all(dir_);
  }

  // Stores plane frame `id` through its own connection.
  void StoreFrame(uint64_t id) {
    auto uploader = client::TerrainMapClient::Connect(server_->address());
    ASSERT_THAT(uploader, IsOk());
    const server::testing::StreamResult streamed = server::testing::StreamAll(
        (*uploader)->stub(), {server::testing::MakePlaneFrameProto(
                                 {.frame_id = id, .acquired_ns = 1'000'000'000 * int64_t(id)})});
    ASSERT_TRUE(streamed.status.ok()) << streamed.status.error_message();
    ASSERT_EQ(streamed.acks.size(), 1u);
    ASSERT_EQ(streamed.acks[0].status().code(), 0) << streamed.acks[0].status().message();
  }

  // A watch of the square in front of the plane frames, its first map taken.
  std::unique_ptr<client::ElevationMapWatch> Watch(client::TerrainMapClient& client) {
    auto watch = client.WatchElevationMap(
        server::testing::ParseText<v1::MapRequest>(server::testing::kFrontSquareMapRequest));
    EXPECT_THAT(watch->WaitUntilSubscribed(absl::Seconds(10)), IsOk());
    EXPECT_THAT(watch->Next(absl::Seconds(10)), IsOk());
    return watch;
  }

  std::string dir_;
  std::optional<ServerProcess> server_;
};

TEST_F(WatchKeepalive, AnIdleWatchKeepsItsConnectionAcrossPings) {
  StoreFrame(1);
  client::ClientOptions options;
  options.keepalive_time = absl::Seconds(6);  // gRPC's server default would strike these
  auto client = client::TerrainMapClient::Connect(server_->address(), options);
  ASSERT_THAT(client, IsOk());
  auto watch = Watch(**client);
  // Three pings' time without a map: the watch stays open ...
  EXPECT_THAT(watch->Next(absl::Seconds(20)), StatusIs(absl::StatusCode::kDeadlineExceeded));
  // ... and the next frame's map still arrives on it.
  StoreFrame(2);
  EXPECT_THAT(watch->Next(absl::Seconds(10)), IsOk());
}

TEST_F(WatchKeepalive, AServerThatStopsAnsweringEndsTheWatchUnavailable) {
  StoreFrame(1);
  client::ClientOptions options;
  options.keepalive_time = absl::Seconds(5);
  options.keepalive_timeout = absl::Seconds(2);
  auto client = client::TerrainMapClient::Connect(server_->address(), options);
  ASSERT_THAT(client, IsOk());
  auto watch = Watch(**client);
  ::kill(server_->pid(), SIGSTOP);  // a link that drops silently looks like this
  EXPECT_THAT(watch->Next(absl::Seconds(30)), StatusIs(absl::StatusCode::kUnavailable));
  ::kill(server_->pid(), SIGCONT);
}

}  // namespace
}  // namespace locus
