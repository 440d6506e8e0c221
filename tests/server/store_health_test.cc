// Health follows whether the frame store can write: NOT_SERVING while it
// cannot (frames are refused with its status), SERVING again within the
// watcher's interval once it can, without waiting for a frame. A store whose
// disk can be "filled" at will stands in for a full disk, which
// tests/integration/full_disk_test.cc makes for real (it needs a mount).

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "server/locus_server.h"
#include "storage/frame_store.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;

// A memory store whose writes fail while `full` is set.
class FillableStore final : public storage::FrameStore {
 public:
  explicit FillableStore(std::atomic<bool>* full)
      : full_(full), inner_(storage::OpenFrameStore("memory").value()) {}
  absl::StatusOr<storage::PutResult> Put(const core::PreprocessedFrame& frame) override {
    if (*full_) return Full();
    return inner_->Put(frame);
  }
  absl::StatusOr<core::PreprocessedFrame> Get(const storage::FrameKey& key) const override {
    return inner_->Get(key);
  }
  absl::StatusOr<std::vector<storage::FrameInfo>> List() const override { return inner_->List(); }
  storage::StoreUsage Usage() const override { return inner_->Usage(); }
  absl::Status CheckWritable() override { return *full_ ? Full() : absl::OkStatus(); }

 private:
  static absl::Status Full() { return absl::ResourceExhaustedError("store: no space left"); }
  std::atomic<bool>* full_;
  std::unique_ptr<storage::FrameStore> inner_;
};

// How long the health check took to answer `want`; nullopt after 5 s.
std::optional<absl::Duration> AwaitHealth(const std::shared_ptr<grpc::Channel>& channel,
                                          const std::string& want) {
  const absl::Time start = absl::Now();
  while (absl::Now() - start < absl::Seconds(5)) {
    if (testing::HealthCheck(channel) == want) return absl::Now() - start;
    absl::SleepFor(absl::Milliseconds(10));
  }
  return std::nullopt;
}

TEST(StoreHealthTest, HealthIsNotServingWhileTheStoreCannotWriteAndServingSoonAfter) {
  std::atomic<bool> full{false};
  ServerOptions options;
  options.listen_address = "";
  options.map_workers = 1;
  absl::StatusOr<std::unique_ptr<LocusServer>> server =
      LocusServer::Start(options, std::make_unique<FillableStore>(&full));
  ASSERT_THAT(server, IsOk());
  const std::shared_ptr<grpc::Channel> channel = (*server)->InProcessChannel();
  auto stub = v1::TerrainMapService::NewStub(channel);
  EXPECT_EQ(testing::HealthCheck(channel), "SERVING");

  full = true;
  const testing::StreamResult refused =
      testing::StreamAll(*stub, {testing::MakePlaneFrameProto({.frame_id = 1})});
  ASSERT_EQ(refused.acks.size(), 1u);
  EXPECT_EQ(refused.acks[0].status().code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(refused.acks[0].status().message(), HasSubstr("no space left"));
  const std::optional<absl::Duration> down = AwaitHealth(channel, "NOT_SERVING");
  ASSERT_NE(down, std::nullopt);
  EXPECT_LE(*down, absl::Seconds(1));
  EXPECT_EQ(testing::HealthCheck(channel, "locus.v1.TerrainMapService"), "NOT_SERVING");

  full = false;
  const std::optional<absl::Duration> up = AwaitHealth(channel, "SERVING");
  ASSERT_NE(up, std::nullopt);
  EXPECT_LE(*up, absl::Seconds(1));
  EXPECT_EQ(testing::HealthCheck(channel, "locus.v1.TerrainMapService"), "SERVING");
  const testing::StreamResult stored =
      testing::StreamAll(*stub, {testing::MakePlaneFrameProto({.frame_id = 1})});
  ASSERT_EQ(stored.acks.size(), 1u);
  EXPECT_EQ(stored.acks[0].status().code(), 0) << stored.acks[0].status().message();
  EXPECT_EQ((*server)->image_queue().size(), 1u);
}

}  // namespace
}  // namespace locus::server
