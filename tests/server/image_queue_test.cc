#include "server/image_queue.h"

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/frame_store.h"
#include "tests/server/image_queue_reads.h"
#include "tests/server/test_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::LoadedFrames;
using testing::MakePlaneFrame;
using testing::PlaneFrameOptions;

MATCHER_P(HoldsValue, expected, "is OK and holds " + ::testing::PrintToString(expected)) {
  if (!arg.ok()) {
    *result_listener << "status is " << arg.status();
    return false;
  }
  return *arg == expected;
}

// Lets a test keep using a store an ImageQueue owns.
class SharedStore final : public storage::FrameStore {
 public:
  explicit SharedStore(std::shared_ptr<storage::FrameStore> inner) : inner_(std::move(inner)) {}
  absl::StatusOr<storage::PutResult> Put(const core::PreprocessedFrame& frame) override {
    return inner_->Put(frame);
  }
  absl::StatusOr<core::PreprocessedFrame> Get(const storage::FrameKey& key) const override {
    ++gets;
    return inner_->Get(key);
  }
  absl::StatusOr<std::vector<storage::FrameInfo>> List() const override { return inner_->List(); }
  storage::StoreUsage Usage() const override { return inner_->Usage(); }

  mutable std::atomic<int> gets{0};

 private:
  std::shared_ptr<storage::FrameStore> inner_;
};

core::RangeFrame Frame(const std::string& source_id, uint64_t frame_id, int64_t acquired_ns) {
  return MakePlaneFrame(
      PlaneFrameOptions{.source_id = source_id, .frame_id = frame_id, .acquired_ns = acquired_ns});
}

std::vector<uint64_t> FrameIds(
    const std::vector<std::shared_ptr<const core::PreprocessedFrame>>& frames) {
  std::vector<uint64_t> ids;
  for (const auto& frame : frames) ids.push_back(frame->frame.frame_id);
  return ids;
}

std::unique_ptr<ImageQueue> MemoryQueue() {
  absl::StatusOr<std::unique_ptr<ImageQueue>> queue =
      ImageQueue::Create(storage::OpenFrameStore("memory").value());
  EXPECT_THAT(queue, IsOk());
  return *std::move(queue);
}

TEST(ImageQueueTest, SnapshotIsNewestAcquisitionFirstWhateverTheArrivalOrder) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  ASSERT_THAT(queue->Ingest(Frame("a", 2, 200)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame("a", 1, 100)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame("a", 4, 400)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame("a", 3, 400)), IsOk());  // tie: larger frame_id first
  EXPECT_THAT(FrameIds(LoadedFrames(*queue, "", 0)), ElementsAre(4, 3, 2, 1));
  EXPECT_EQ(queue->size(), 4u);
}

TEST(ImageQueueTest, SnapshotFiltersBySourceAndCapsTheCount) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  ASSERT_THAT(queue->Ingest(Frame("a", 1, 100)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame("b", 2, 200)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame("a", 3, 300)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame("b", 4, 400)), IsOk());
  EXPECT_THAT(FrameIds(LoadedFrames(*queue, "a", 0)), ElementsAre(3, 1));
  EXPECT_THAT(FrameIds(LoadedFrames(*queue, "b", 1)), ElementsAre(4));
  EXPECT_THAT(FrameIds(LoadedFrames(*queue, "", 3)), ElementsAre(4, 3, 2));
  EXPECT_THAT(FrameIds(LoadedFrames(*queue, "c", 0)), ElementsAre());
}

TEST(ImageQueueTest, ASnapshotIsUnchangedByLaterFrames) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  ASSERT_THAT(queue->Ingest(Frame("a", 1, 100)), IsOk());
  auto snapshot = LoadedFrames(*queue, "", 0);
  ASSERT_THAT(queue->Ingest(Frame("a", 2, 200)), IsOk());
  EXPECT_THAT(FrameIds(snapshot), ElementsAre(1));
  EXPECT_THAT(FrameIds(LoadedFrames(*queue, "", 0)), ElementsAre(2, 1));
}

TEST(ImageQueueTest, IngestPreprocessesTheFrame) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  ASSERT_THAT(queue->Ingest(Frame("a", 1, 100)), IsOk());
  const auto snapshot = LoadedFrames(*queue, "", 0);
  ASSERT_EQ(snapshot.size(), 1u);
  EXPECT_EQ(snapshot[0]->range_m.rows, 64);
  EXPECT_EQ(snapshot[0]->range_m.cols, 64);
  const core::PreprocessStats& stats = snapshot[0]->stats;
  EXPECT_GT(snapshot[0]->valid_pixels, 0)
      << "rejected: no_return " << stats.no_return << ", known_region_defects "
      << stats.known_region_defects << ", low_reflectance " << stats.low_reflectance
      << ", beyond_ambiguity " << stats.beyond_ambiguity << ", robot_legs " << stats.robot_legs
      << ", mixed_pixels " << stats.mixed_pixels;
}

TEST(ImageQueueTest, DuplicateIsNotStoredTwice) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  EXPECT_THAT(queue->Ingest(Frame("a", 1, 100)), HoldsValue(true));
  EXPECT_THAT(queue->Ingest(Frame("a", 1, 100)), HoldsValue(false));
  EXPECT_EQ(queue->size(), 1u);
  EXPECT_EQ(queue->stats().counters().frames_stored, 1u);
  EXPECT_EQ(queue->stats().counters().frames_refused, 0u);
}

TEST(ImageQueueTest, InconsistentFrameIsRefusedNamingTheField) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  core::RangeFrame frame = Frame("a", 1, 100);
  frame.reflectance.pop_back();
  EXPECT_THAT(queue->Ingest(frame),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("reflectance")));
  EXPECT_EQ(queue->size(), 0u);
  EXPECT_EQ(queue->stats().counters().frames_refused, 1u);
}

TEST(ImageQueueTest, CreateLoadsEveryStoredFrame) {
  auto store = std::shared_ptr<storage::FrameStore>(storage::OpenFrameStore("memory").value());
  {
    auto queue = ImageQueue::Create(std::make_unique<SharedStore>(store));
    ASSERT_THAT(queue, IsOk());
    ASSERT_THAT((*queue)->Ingest(Frame("a", 1, 100)), IsOk());
    ASSERT_THAT((*queue)->Ingest(Frame("b", 2, 300)), IsOk());
    ASSERT_THAT((*queue)->Ingest(Frame("a", 3, 200)), IsOk());
  }
  auto reopened_store_owned = std::make_unique<SharedStore>(store);
  SharedStore* reopened_store = reopened_store_owned.get();
  auto reopened = ImageQueue::Create(std::move(reopened_store_owned));
  ASSERT_THAT(reopened, IsOk());
  // Nothing was read back (no re-preprocessing): only metadata was listed.
  EXPECT_EQ(reopened_store->gets, 0);
  EXPECT_EQ((*reopened)->Infos().size(), 3u);
  EXPECT_THAT(FrameIds(LoadedFrames(**reopened, "", 0)), ElementsAre(2, 3, 1));
  EXPECT_EQ(reopened_store->gets, 3);  // read on first use...
  EXPECT_THAT(FrameIds(LoadedFrames(**reopened, "", 0)), ElementsAre(2, 3, 1));
  EXPECT_EQ(reopened_store->gets, 3);  // ...then cached
  EXPECT_EQ((*reopened)->stats().counters().frames_stored, 0u);
  // A frame loaded at start-up is a duplicate when re-sent.
  EXPECT_THAT((*reopened)->Ingest(Frame("a", 1, 100)), HoldsValue(false));
  EXPECT_EQ((*reopened)->size(), 3u);
}

TEST(ImageQueueTest, InfosAreNewestFirstWithTheFramesPosesAndBoundingBox) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  ASSERT_THAT(queue->Ingest(Frame("a", 1, 100)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame("b", 2, 300)), IsOk());
  ASSERT_THAT(queue->Ingest(Frame("a", 3, 200)), IsOk());
  const std::vector<FrameInfo> infos = queue->Infos();
  ASSERT_EQ(infos.size(), 3u);
  EXPECT_EQ(infos[0].key, (storage::FrameKey{"b", 2}));
  EXPECT_EQ(infos[1].key, (storage::FrameKey{"a", 3}));
  EXPECT_EQ(infos[2].key, (storage::FrameKey{"a", 1}));
  EXPECT_EQ(infos[0].acquired_ns, 300);
  const core::RangeFrame expected = Frame("b", 2, 300);
  EXPECT_TRUE(infos[0].sensor_in_world.isApprox(expected.sensor_in_world, 1e-12));
  EXPECT_EQ(infos[0].scanner.rows, 64);
  // The plane is at z = 0: the valid points' box straddles it.
  EXPECT_GT(infos[0].valid_pixels, 0);
  EXPECT_NEAR(infos[0].points_min_world_m.z(), 0.0, 0.5);
  EXPECT_NEAR(infos[0].points_max_world_m.z(), 0.0, 0.5);
  EXPECT_LT(infos[0].points_min_world_m.x(), infos[0].points_max_world_m.x());

  ASSERT_EQ(queue->Infos("a").size(), 2u);
  EXPECT_EQ(queue->Infos("a", 1).front().key.frame_id, 3u);
  EXPECT_TRUE(queue->Infos("c").empty());
}

TEST(ImageQueueTest, LoadReturnsTheStoredFrameOrNotFound) {
  std::unique_ptr<ImageQueue> queue = MemoryQueue();
  ASSERT_THAT(queue->Ingest(Frame("a", 1, 100)), IsOk());
  const absl::StatusOr<std::shared_ptr<const core::PreprocessedFrame>> frame =
      queue->Load({"a", 1});
  ASSERT_THAT(frame, IsOk());
  EXPECT_EQ((*frame)->frame.frame_id, 1u);
  EXPECT_EQ((*frame)->range_m.rows, 64);
  EXPECT_THAT(queue->Load({"a", 2}), StatusIs(absl::StatusCode::kNotFound, HasSubstr("a/2")));
}

TEST(ImageQueueTest, CacheStaysWithinItsBudgetAndMissesReadTheStore) {
  const std::size_t frame_bytes =
      DecodedFrameBytes(CachedFormOf(core::PreprocessFrame(Frame("a", 1, 100)).value()));
  auto store = std::make_unique<SharedStore>(
      std::shared_ptr<storage::FrameStore>(storage::OpenFrameStore("memory").value()));
  SharedStore* counting = store.get();
  auto queue = ImageQueue::Create(std::move(store), {}, 2 * frame_bytes + frame_bytes / 2);
  ASSERT_THAT(queue, IsOk());
  for (uint64_t id = 1; id <= 5; ++id) {
    ASSERT_THAT((*queue)->Ingest(Frame("a", id, static_cast<int64_t>(id) * 100)), IsOk());
    EXPECT_LE((*queue)->cache_usage().bytes, (*queue)->cache_usage().budget_bytes);
  }
  EXPECT_EQ((*queue)->cache_usage().frames, 2u);  // the two newest
  EXPECT_EQ(counting->gets, 0);
  EXPECT_THAT((*queue)->Load({"a", 5}), IsOk());
  EXPECT_EQ(counting->gets, 0);
  // A miss reads the store; the frame is then cached, the least recently
  // used evicted.
  const auto oldest = (*queue)->Load({"a", 1});
  ASSERT_THAT(oldest, IsOk());
  EXPECT_EQ((*oldest)->frame.frame_id, 1u);
  EXPECT_EQ(counting->gets, 1);
  EXPECT_THAT((*queue)->Load({"a", 1}), IsOk());
  EXPECT_EQ(counting->gets, 1);
  EXPECT_THAT((*queue)->Load({"a", 4}), IsOk());  // evicted by frame 1
  EXPECT_EQ(counting->gets, 2);
  EXPECT_EQ((*queue)->cache_usage().frames, 2u);
  // Every frame is still served.
  EXPECT_THAT(FrameIds(LoadedFrames(**queue, "", 0)), ElementsAre(5, 4, 3, 2, 1));
  EXPECT_LE((*queue)->cache_usage().bytes, (*queue)->cache_usage().budget_bytes);
}

TEST(ImageQueueTest, FramesInUseOutliveTheirEvictionFromTheCache) {
  auto queue = ImageQueue::Create(storage::OpenFrameStore("memory").value(), {}, /*cache_bytes=*/0);
  ASSERT_THAT(queue, IsOk());
  ASSERT_THAT((*queue)->Ingest(Frame("a", 1, 100)), IsOk());
  EXPECT_EQ((*queue)->cache_usage().frames, 0u);
  const auto snapshot = LoadedFrames(**queue, "", 0);
  ASSERT_EQ(snapshot.size(), 1u);
  for (uint64_t id = 2; id <= 4; ++id) {
    ASSERT_THAT((*queue)->Ingest(Frame("a", id, static_cast<int64_t>(id) * 100)), IsOk());
  }
  EXPECT_EQ(snapshot[0]->frame.frame_id, 1u);
  EXPECT_EQ(snapshot[0]->range_m.rows, 64);
  EXPECT_GT(snapshot[0]->valid_pixels, 0);
}

TEST(ImageQueueTest, FramesTheStoreReclaimsAreDropped) {
  auto queue = ImageQueue::Create(
      storage::OpenFrameStore("memory", {storage::RetentionPolicy{.max_frames = 3}}).value());
  ASSERT_THAT(queue, IsOk());
  for (uint64_t id = 1; id <= 6; ++id) {
    ASSERT_THAT((*queue)->Ingest(Frame("a", id, static_cast<int64_t>(id) * 100)), IsOk());
  }
  EXPECT_EQ((*queue)->size(), 3u);
  EXPECT_THAT(FrameIds(LoadedFrames(**queue, "", 0)), ElementsAre(6, 5, 4));
  EXPECT_EQ((*queue)->Infos().back().key.frame_id, 4u);
  EXPECT_THAT((*queue)->Load({"a", 3}), StatusIs(absl::StatusCode::kNotFound));
  EXPECT_LE((*queue)->cache_usage().frames, 3u);
  EXPECT_EQ((*queue)->stats().counters().frames_stored, 6u);
}

TEST(ImageQueueTest, ALateFrameOutsideRetentionIsRefusedAndNotAnnounced) {
  auto queue = ImageQueue::Create(
      storage::OpenFrameStore("memory", {storage::RetentionPolicy{.max_frames = 2}}).value());
  ASSERT_THAT(queue, IsOk());
  std::vector<uint64_t> announced;
  auto listener = (*queue)->AddFrameListener(
      [&](const core::PreprocessedFrame& frame) { announced.push_back(frame.frame.frame_id); });
  for (uint64_t id : {5, 6, 7}) {
    ASSERT_THAT((*queue)->Ingest(Frame("a", id, static_cast<int64_t>(id) * 100)), IsOk());
  }
  EXPECT_THAT((*queue)->Ingest(Frame("a", 1, 100)),
              StatusIs(absl::StatusCode::kOutOfRange, HasSubstr("frame.acquired_ns")));
  EXPECT_THAT(announced, ElementsAre(5, 6, 7));
  EXPECT_THAT(FrameIds(LoadedFrames(**queue, "", 0)), ElementsAre(7, 6));
  EXPECT_EQ((*queue)->stats().counters().frames_refused, 1u);
}

TEST(ImageQueueTest, SnapshotsDuringIngestAndReclaimingStaySortedAndWhole) {
  locus::testing::TempDir dir;
  const std::size_t frame_bytes =
      DecodedFrameBytes(CachedFormOf(core::PreprocessFrame(Frame("a", 1, 100)).value()));
  auto queue =
      ImageQueue::Create(storage::OpenFrameStore("rocksdb:" + dir.path() + "/store",
                                                 {storage::RetentionPolicy{.max_frames = 16}})
                             .value(),
                         {}, 3 * frame_bytes);
  ASSERT_THAT(queue, IsOk());
  std::atomic<bool> done{false};
  std::atomic<int> bad_snapshots{0}, snapshots{0};
  std::thread reader([&] {
    while (!done) {
      const auto snapshot = LoadedFrames(**queue, "", 0);
      for (std::size_t k = 0; k + 1 < snapshot.size(); ++k) {
        if (snapshot[k]->frame.acquired_ns < snapshot[k + 1]->frame.acquired_ns) ++bad_snapshots;
      }
      for (const auto& frame : snapshot) {
        if (frame->range_m.rows != 64 || frame->valid_pixels == 0) ++bad_snapshots;
      }
      ++snapshots;
    }
  });
  std::vector<std::thread> writers;
  for (int t = 0; t < 2; ++t) {
    writers.emplace_back([&, t] {
      for (uint64_t i = 0; i < 30; ++i) {
        const uint64_t id = 1 + 2 * i + static_cast<uint64_t>(t);
        EXPECT_THAT((*queue)->Ingest(Frame("a", id, static_cast<int64_t>(id) * 1'000'000'000)),
                    IsOk());
      }
    });
  }
  for (std::thread& writer : writers) writer.join();
  done = true;
  reader.join();
  EXPECT_EQ(bad_snapshots, 0);
  EXPECT_GT(snapshots, 0);
  EXPECT_GE((*queue)->size(), 16u);
  // Plus at most a bucket (2 frames, one more for each concurrent writer).
  EXPECT_LE((*queue)->size(), 20u);
  EXPECT_EQ((*queue)->Infos().front().key.frame_id, 60u);
  EXPECT_LE((*queue)->cache_usage().bytes, 3 * frame_bytes);
  EXPECT_THAT(FrameIds(LoadedFrames(**queue, "", 3)), ElementsAre(60, 59, 58));
}

}  // namespace
}  // namespace locus::server
