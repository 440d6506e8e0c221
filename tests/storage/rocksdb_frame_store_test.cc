#include "storage/rocksdb_frame_store.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "storage/frame_store.h"
#include "storage/internal/record_format.h"
#include "tests/proto/test_frames.h"
#include "tests/storage/stored_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::storage {
namespace {

using ::locus::testing::ExpectSameFrame;
using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

// The store's database opened directly, with its column families (the
// store must be closed). Edits go to the first time bucket.
class RawDb {
 public:
  explicit RawDb(const std::string& dir) {
    std::vector<std::string> names;
    EXPECT_TRUE(rocksdb::DB::ListColumnFamilies(rocksdb::DBOptions(), dir, &names).ok());
    std::vector<rocksdb::ColumnFamilyDescriptor> descriptors;
    for (const std::string& name : names)
      descriptors.emplace_back(name, rocksdb::ColumnFamilyOptions());
    rocksdb::DB* db = nullptr;
    const rocksdb::Status status =
        rocksdb::DB::Open(rocksdb::DBOptions(), dir, descriptors, &handles_, &db);
    EXPECT_TRUE(status.ok()) << status.ToString();
    db_.reset(db);
    for (rocksdb::ColumnFamilyHandle* handle : handles_) {
      if (bucket_ == nullptr && handle->GetName().starts_with("bucket-")) bucket_ = handle;
    }
    EXPECT_NE(bucket_, nullptr);
  }
  ~RawDb() {
    for (rocksdb::ColumnFamilyHandle* handle : handles_) {
      EXPECT_TRUE(db_->DestroyColumnFamilyHandle(handle).ok());
    }
    EXPECT_TRUE(db_->Close().ok());
  }
  void Put(const std::string& key, const std::string& value) {
    rocksdb::WriteOptions options;
    options.sync = true;
    ASSERT_TRUE(db_->Put(options, bucket_, key, value).ok());
  }
  std::string Get(const std::string& key) {
    std::string value;
    EXPECT_TRUE(db_->Get(rocksdb::ReadOptions(), bucket_, key, &value).ok());
    return value;
  }
  void Delete(const std::string& key) {
    rocksdb::WriteOptions options;
    options.sync = true;
    ASSERT_TRUE(db_->Delete(options, bucket_, key).ok());
  }

 private:
  std::unique_ptr<rocksdb::DB> db_;
  std::vector<rocksdb::ColumnFamilyHandle*> handles_;
  rocksdb::ColumnFamilyHandle* bucket_ = nullptr;
};

void RawPut(const std::string& dir, const std::string& key, const std::string& value) {
  RawDb(dir).Put(key, value);
}

std::string RawGet(const std::string& dir, const std::string& key) { return RawDb(dir).Get(key); }

class RocksDbFrameStoreTest : public ::testing::Test {
 protected:
  std::unique_ptr<FrameStore> Open(const RetentionPolicy& retention = {}) {
    absl::StatusOr<std::unique_ptr<FrameStore>> store =
        OpenFrameStore("rocksdb:" + db_dir(), {retention});
    EXPECT_THAT(store, IsOk());
    return store.ok() ? *std::move(store) : nullptr;
  }
  std::string db_dir() const { return dir_.path() + "/nested/db"; }

  locus::testing::TempDir dir_;
};

TEST_F(RocksDbFrameStoreTest, ReopenedStoreFindsEveryFrameNewestFirst) {
  constexpr int kFrames = 20;
  {
    std::unique_ptr<FrameStore> store = Open();
    ASSERT_NE(store, nullptr);
    for (int i = 0; i < kFrames; ++i) {
      // Acquisition order differs from frame id order.
      const int64_t acquired_ns = (i * 7) % kFrames * 1000;
      ASSERT_THAT(store->Put(MakeStoredFrame(i % 2 ? "odd" : "even", i, acquired_ns, 16, 16, i)),
                  IsOk());
    }
  }
  std::unique_ptr<FrameStore> store = Open();
  ASSERT_NE(store, nullptr);
  const std::vector<FrameInfo> list = store->List().value();
  ASSERT_EQ(list.size(), static_cast<std::size_t>(kFrames));
  for (std::size_t k = 0; k + 1 < list.size(); ++k) {
    EXPECT_GT(list[k].acquired_ns, list[k + 1].acquired_ns);
  }
  for (int i = 0; i < kFrames; ++i) {
    const std::string source = i % 2 ? "odd" : "even";
    const absl::StatusOr<core::PreprocessedFrame> got =
        store->Get({source, static_cast<uint64_t>(i)});
    ASSERT_THAT(got, IsOk());
    ExpectSameFrame(*got, MakeStoredFrame(source, i, (i * 7) % kFrames * 1000, 16, 16, i));
  }
  // Keys stored before the reopen are still duplicates.
  EXPECT_FALSE(store->Put(MakeStoredFrame("odd", 1, 7000, 16, 16, 1)).value().newly_stored);
}

TEST_F(RocksDbFrameStoreTest, FullSizeFrameSurvivesReopen) {
  const core::PreprocessedFrame frame = MakeStoredFrame("scanner", 1, 123, 256, 256, 3);
  {
    std::unique_ptr<FrameStore> store = Open();
    ASSERT_THAT(store->Put(frame), IsOk());
  }
  const absl::StatusOr<core::PreprocessedFrame> got = Open()->Get({"scanner", 1});
  ASSERT_THAT(got, IsOk());
  ExpectSameFrame(*got, frame);
}

TEST_F(RocksDbFrameStoreTest, GarbageUnderAKeyIsDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeStoredFrame("s", 5, 10)), IsOk()); }
  RawPut(db_dir(), internal::RecordKey({"s", 5}), "definitely not a frame record");
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("s/5")));
}

TEST_F(RocksDbFrameStoreTest, FlippedPayloadBitIsDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeStoredFrame("s", 5, 10)), IsOk()); }
  std::string record = RawGet(db_dir(), internal::RecordKey({"s", 5}));
  ASSERT_GT(record.size(), 100u);
  record[record.size() / 2] ^= 0x04;
  RawPut(db_dir(), internal::RecordKey({"s", 5}), record);
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("checksum")));
}

TEST_F(RocksDbFrameStoreTest, TruncatedRecordIsDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeStoredFrame("s", 5, 10)), IsOk()); }
  const std::string record = RawGet(db_dir(), internal::RecordKey({"s", 5}));
  RawPut(db_dir(), internal::RecordKey({"s", 5}), record.substr(0, 8));
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss));
}

TEST_F(RocksDbFrameStoreTest, RecordOfAnotherKeyIsDataLoss) {
  {
    std::unique_ptr<FrameStore> store = Open();
    ASSERT_THAT(store->Put(MakeStoredFrame("s", 5, 10)), IsOk());
    ASSERT_THAT(store->Put(MakeStoredFrame("s", 6, 20)), IsOk());
  }
  RawPut(db_dir(), internal::RecordKey({"s", 5}), RawGet(db_dir(), internal::RecordKey({"s", 6})));
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("s/6")));
}

TEST_F(RocksDbFrameStoreTest, CorruptIndexEntryFailsOpenWithDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeStoredFrame("s", 5, 10)), IsOk()); }
  RawPut(db_dir(), internal::IndexKey({"s", 5}), "xx");
  EXPECT_THAT(OpenFrameStore("rocksdb:" + db_dir()),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("s/5")));
}

TEST_F(RocksDbFrameStoreTest, FlippedIndexBitFailsOpenWithDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeStoredFrame("s", 5, 10)), IsOk()); }
  std::string entry = RawGet(db_dir(), internal::IndexKey({"s", 5}));
  entry[entry.size() - 3] ^= 0x10;
  RawPut(db_dir(), internal::IndexKey({"s", 5}), entry);
  EXPECT_THAT(OpenFrameStore("rocksdb:" + db_dir()),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("checksum")));
}

TEST_F(RocksDbFrameStoreTest, MissingRecordOfAnIndexedFrameIsDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeStoredFrame("s", 5, 10)), IsOk()); }
  RawDb(db_dir()).Delete(internal::RecordKey({"s", 5}));
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("s/5")));
}

// A damaged record (its index entry intact) is replaced by a re-send of the
// frame it held, which the index entry's tags identify: ingest heals it
// instead of answering DATA_LOSS for good.
TEST_F(RocksDbFrameStoreTest, ResendingTheFrameOfADamagedRecordReplacesIt) {
  const core::PreprocessedFrame frame = MakeStoredFrame("s", 5, 10);
  uint64_t record_bytes = 0;
  {
    absl::StatusOr<PutResult> put = Open()->Put(frame);
    ASSERT_THAT(put, IsOk());
    record_bytes = put->record_bytes;
  }
  for (const bool flip : {true, false}) {  // a flipped bit, then a missing record
    if (flip) {
      std::string record = RawGet(db_dir(), internal::RecordKey({"s", 5}));
      record[record.size() / 2] ^= 0x04;
      RawPut(db_dir(), internal::RecordKey({"s", 5}), record);
    } else {
      RawDb(db_dir()).Delete(internal::RecordKey({"s", 5}));
    }
    std::unique_ptr<FrameStore> store = Open();
    ASSERT_THAT(store->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss));
    absl::StatusOr<PutResult> healed = store->Put(frame);
    ASSERT_THAT(healed, IsOk()) << flip;
    EXPECT_TRUE(healed->newly_stored) << flip;
    EXPECT_TRUE(healed->replaced_damaged) << flip;
    absl::StatusOr<core::PreprocessedFrame> got = store->Get({"s", 5});
    ASSERT_THAT(got, IsOk()) << flip;
    ExpectSameFrame(*got, frame);
    EXPECT_EQ(store->Usage().frames, 1u) << flip;
    EXPECT_EQ(store->Usage().record_bytes, record_bytes) << flip;
    // Healed once: the next re-send is a plain duplicate.
    absl::StatusOr<PutResult> again = store->Put(frame);
    ASSERT_THAT(again, IsOk());
    EXPECT_FALSE(again->newly_stored);
    EXPECT_FALSE(again->replaced_damaged);
  }
  std::unique_ptr<FrameStore> reopened = Open();
  ASSERT_THAT(reopened->Get({"s", 5}), IsOk());
  EXPECT_EQ(reopened->Usage().frames, 1u);
}

TEST_F(RocksDbFrameStoreTest, AnotherFrameUnderADamagedRecordsKeyIsRefusedAndTheDamageStays) {
  { ASSERT_THAT(Open()->Put(MakeStoredFrame("s", 5, 10, 24, 40, 7)), IsOk()); }
  RawPut(db_dir(), internal::RecordKey({"s", 5}), "definitely not a frame record");
  std::unique_ptr<FrameStore> store = Open();
  // Other samples, and another acquisition time.
  for (const core::PreprocessedFrame& other :
       {MakeStoredFrame("s", 5, 10, 24, 40, 8), MakeStoredFrame("s", 5, 11, 24, 40, 7)}) {
    EXPECT_THAT(store->Put(other).status(),
                StatusIs(absl::StatusCode::kAlreadyExists, HasSubstr("s/5")));
  }
  EXPECT_THAT(store->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss));
}

TEST_F(RocksDbFrameStoreTest, StoreOfTheRawFrameFormatIsRefused) {
  {
    // Format 1 kept raw frames in the default column family.
    std::filesystem::create_directories(db_dir());
    rocksdb::Options options;
    options.create_if_missing = true;
    rocksdb::DB* db = nullptr;
    ASSERT_TRUE(rocksdb::DB::Open(options, db_dir(), &db).ok());
    ASSERT_TRUE(db->Put(rocksdb::WriteOptions(), internal::RecordKey({"s", 1}), "old").ok());
    ASSERT_TRUE(db->Close().ok());
    delete db;
  }
  EXPECT_THAT(OpenFrameStore("rocksdb:" + db_dir()),
              StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr("format 1")));
}

TEST_F(RocksDbFrameStoreTest, ReopeningWithATighterPolicyReclaimsAtOnce) {
  {
    std::unique_ptr<FrameStore> store = Open();
    for (int i = 0; i < 40; ++i) {
      ASSERT_THAT(store->Put(MakeStoredFrame("s", i, int64_t{i} * 1000, 8, 8, i)), IsOk());
    }
  }
  // Unlimited retention made one bucket; frames stay until newer buckets
  // fill the budget, so nothing is lost yet.
  EXPECT_EQ(Open(RetentionPolicy{.max_frames = 8})->Usage().frames, 40u);
  {
    std::unique_ptr<FrameStore> store = Open(RetentionPolicy{.max_frames = 8});
    for (int i = 40; i < 60; ++i) {
      ASSERT_THAT(store->Put(MakeStoredFrame("s", i, int64_t{i} * 1000, 8, 8, i)), IsOk());
    }
  }
  const std::unique_ptr<FrameStore> store = Open(RetentionPolicy{.max_frames = 8});
  EXPECT_GE(store->Usage().frames, 8u);
  EXPECT_LE(store->Usage().frames, 10u);
  EXPECT_EQ(store->List().value().back().key.frame_id, 60u - store->Usage().frames);
}

// Bytes of the regular files under `dir`: what the store takes on disk.
uint64_t BytesOnDisk(const std::string& dir) {
  uint64_t bytes = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) bytes += entry.file_size();
  }
  return bytes;
}

TEST_F(RocksDbFrameStoreTest, OnDiskSizeAfterReclaimingIsAtMostHalfAgainTheLiveData) {
  // 128 x 128 frames (~150 KB records), a budget of 50 frames;
  // three budgets' worth written, so the oldest buckets have been dropped
  // again and again.
  const core::PreprocessedFrame probe = MakeStoredFrame("s", 0, 0, 128, 128, 0);
  const uint64_t frame_bytes = internal::EncodeFrameRecord(probe).size();
  const RetentionPolicy policy{.max_bytes = 50 * frame_bytes};
  std::unique_ptr<FrameStore> store = Open(policy);
  ASSERT_NE(store, nullptr);
  uint64_t evicted = 0;
  core::PreprocessedFrame frame = probe;
  for (int i = 0; i < 150; ++i) {
    // One preprocessed frame re-keyed: the store does not look at pixels.
    frame.frame.frame_id = static_cast<uint64_t>(i);
    frame.frame.acquired_ns = int64_t{i} * 500'000'000;
    const absl::StatusOr<PutResult> put = store->Put(frame);
    ASSERT_THAT(put, IsOk());
    evicted += put->evicted.size();
  }
  const StoreUsage usage = store->Usage();
  const uint64_t on_disk = BytesOnDisk(db_dir());
  const double ratio = static_cast<double>(on_disk) / static_cast<double>(usage.record_bytes);
  std::printf(
      "on disk %.2f MB, live %.2f MB in %llu frames (budget %.2f MB, %llu evicted): "
      "on-disk / live = %.3f\n",
      on_disk / 1e6, usage.record_bytes / 1e6, static_cast<unsigned long long>(usage.frames),
      policy.max_bytes / 1e6, static_cast<unsigned long long>(evicted), ratio);
  EXPECT_GT(evicted, 90u);
  EXPECT_GE(usage.record_bytes, policy.max_bytes);  // nothing within retention lost
  EXPECT_LE(ratio, 1.5);
  for (const auto& entry : std::filesystem::directory_iterator(db_dir())) {
    if (ratio > 1.5)
      std::printf("  %s %llu\n", entry.path().filename().c_str(),
                  static_cast<unsigned long long>(entry.is_regular_file() ? entry.file_size() : 0));
  }
}

TEST_F(RocksDbFrameStoreTest, SecondOpenOfTheSameDirectoryIsUnavailable) {
  std::unique_ptr<FrameStore> store = Open();
  ASSERT_NE(store, nullptr);
  EXPECT_THAT(OpenFrameStore("rocksdb:" + db_dir()),
              StatusIs(absl::StatusCode::kUnavailable, HasSubstr(db_dir())));
}

TEST_F(RocksDbFrameStoreTest, DirectoryThatIsAFileIsRefused) {
  const std::string file = dir_.path() + "/file";
  std::FILE* f = std::fopen(file.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
  const absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenFrameStore("rocksdb:" + file);
  EXPECT_FALSE(store.ok());
  EXPECT_THAT(store.status().message(), HasSubstr(file));
}

}  // namespace
}  // namespace locus::storage
