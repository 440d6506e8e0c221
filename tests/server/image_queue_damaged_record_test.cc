// A frame whose stored record is damaged (its index entry intact) is healed
// by re-sending it: the Image Queue takes the re-sent frame as newly stored,
// in place of the damaged one, once (no second entry), and serves it.

#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "server/image_queue.h"
#include "storage/frame_store.h"
#include "storage/internal/record_format.h"
#include "tests/server/test_frames.h"
#include "tests/storage/stored_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::StatusIs;
using testing::MakePlaneFrame;
using testing::PlaneFrameOptions;

// Overwrites the record of `key` in every time bucket of the (closed) store.
void DamageRecord(const std::string& dir, const storage::FrameKey& key) {
  std::vector<std::string> names;
  ASSERT_TRUE(rocksdb::DB::ListColumnFamilies(rocksdb::DBOptions(), dir, &names).ok());
  std::vector<rocksdb::ColumnFamilyDescriptor> descriptors;
  for (const std::string& name : names)
    descriptors.emplace_back(name, rocksdb::ColumnFamilyOptions());
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  rocksdb::DB* db = nullptr;
  ASSERT_TRUE(rocksdb::DB::Open(rocksdb::DBOptions(), dir, descriptors, &handles, &db).ok());
  rocksdb::WriteOptions sync;
  sync.sync = true;
  for (rocksdb::ColumnFamilyHandle* handle : handles) {
    if (handle->GetName().starts_with("bucket-")) {
      EXPECT_TRUE(db->Put(sync, handle, storage::internal::RecordKey(key), "damaged").ok());
    }
    EXPECT_TRUE(db->DestroyColumnFamilyHandle(handle).ok());
  }
  EXPECT_TRUE(db->Close().ok());
  delete db;
}

std::unique_ptr<ImageQueue> OpenQueue(const std::string& dir) {
  absl::StatusOr<std::unique_ptr<ImageQueue>> queue =
      ImageQueue::Create(storage::OpenFrameStore("rocksdb:" + dir).value());
  EXPECT_THAT(queue, IsOk());
  return queue.ok() ? *std::move(queue) : nullptr;
}

TEST(ImageQueueDamagedRecordTest, ResendingTheFrameReplacesTheDamagedRecordOnce) {
  locus::testing::TempDir dir;
  const std::string store = dir.path() + "/store";
  const core::RangeFrame frame = MakePlaneFrame(PlaneFrameOptions{.frame_id = 4});
  const core::RangeFrame other = MakePlaneFrame(PlaneFrameOptions{.frame_id = 5});
  {
    std::unique_ptr<ImageQueue> queue = OpenQueue(store);
    ASSERT_THAT(queue->Ingest(frame), IsOk());
    ASSERT_THAT(queue->Ingest(other), IsOk());
  }
  ASSERT_NO_FATAL_FAILURE(DamageRecord(store, {"test-scanner", 4}));

  std::unique_ptr<ImageQueue> queue = OpenQueue(store);
  ASSERT_EQ(queue->size(), 2u);
  EXPECT_THAT(queue->Load({"test-scanner", 4}), StatusIs(absl::StatusCode::kDataLoss));
  absl::StatusOr<bool> healed = queue->Ingest(frame);
  ASSERT_THAT(healed, IsOk());
  EXPECT_TRUE(*healed) << "stored anew, not answered duplicate";
  EXPECT_EQ(queue->size(), 2u);
  EXPECT_EQ(queue->Infos().size(), 2u);
  absl::StatusOr<std::shared_ptr<const core::PreprocessedFrame>> loaded =
      queue->Load({"test-scanner", 4});
  ASSERT_THAT(loaded, IsOk());
  EXPECT_TRUE(locus::testing::SameBits((*loaded)->range_m, core::PreprocessFrame(frame)->range_m));
  absl::StatusOr<bool> again = queue->Ingest(frame);
  ASSERT_THAT(again, IsOk());
  EXPECT_FALSE(*again) << "healed once: a duplicate now";
}

}  // namespace
}  // namespace locus::server
