// Two Image Queue Managers over one PostgreSQL database (server replicas):
// what one learns of a frame the other ingested is what the other holds,
// record size and receive time included. A real cluster
// (tests/support/test_postgres.h).

#include <memory>
#include <string>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"
#include "server/image_queue.h"
#include "storage/frame_store.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;

class ImageQueueReplicasTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto database = locus::testing::TestPostgres::NewSharedDatabase();
    ASSERT_THAT(database, IsOk());
    database_ = *std::move(database);
  }
  void TearDown() override {
    a_.reset();  // before the database is dropped
    b_.reset();
  }

  std::unique_ptr<ImageQueue> Replica() {
    auto store = storage::OpenFrameStore("postgres:" + database_->uri());
    EXPECT_THAT(store, IsOk());
    if (!store.ok()) return nullptr;
    auto queue = ImageQueue::Create(*std::move(store));
    EXPECT_THAT(queue, IsOk());
    return queue.ok() ? *std::move(queue) : nullptr;
  }

  std::unique_ptr<locus::testing::TestPostgres::Database> database_;
  std::unique_ptr<ImageQueue> a_;
  std::unique_ptr<ImageQueue> b_;
};

TEST_F(ImageQueueReplicasTest, AFrameAnotherReplicaIngestedHasItsRecordSizeAndReceiveTime) {
  a_ = Replica();
  b_ = Replica();
  ASSERT_NE(a_, nullptr);
  ASSERT_NE(b_, nullptr);
  // Frame 1: B holds it once it listens (its first resync or a notification);
  // frame 2 then reaches B by notification, the path under test.
  const int64_t now_ns = absl::ToUnixNanos(absl::Now());
  for (uint64_t id : {1, 2}) {
    ASSERT_THAT(a_->Ingest(testing::MakePlaneFrame(
                    {.source_id = "rover", .frame_id = id, .acquired_ns = now_ns + int64_t(id)})),
                IsOk());
    const absl::Time deadline = absl::Now() + absl::Seconds(30);
    while (b_->size() < id && absl::Now() < deadline) absl::SleepFor(absl::Milliseconds(20));
    ASSERT_EQ(b_->size(), id);
  }

  const std::vector<FrameInfo> on_a = a_->Infos();
  const std::vector<FrameInfo> on_b = b_->Infos();
  ASSERT_EQ(on_a.size(), 2u);
  ASSERT_EQ(on_b.size(), 2u);
  ASSERT_EQ(on_b[0].key.frame_id, 2u);  // newest first
  EXPECT_GT(on_a[0].stored_bytes, 0u);
  EXPECT_EQ(on_b[0].stored_bytes, on_a[0].stored_bytes);
  EXPECT_GT(on_a[0].received_ns, 0);
  EXPECT_EQ(on_b[0].received_ns, on_a[0].received_ns);
  EXPECT_EQ(on_b[0].valid_pixels, on_a[0].valid_pixels);
  // B took frame 2's pixels into its cache while reading it.
  EXPECT_GT(b_->cache_usage().bytes, 0u);
}

}  // namespace
}  // namespace locus::server
