#include "storage/rocksdb_frame_store.h"

#include <cstdio>
#include <memory>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "storage/frame_store.h"
#include "storage/internal/record_format.h"
#include "tests/proto/test_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::storage {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MakeTestFrame;
using ::locus::testing::StatusIs;
using ::testing::HasSubstr;

// Opens the store's database directly (the store must be closed).
std::unique_ptr<rocksdb::DB> OpenRaw(const std::string& dir) {
  rocksdb::DB* db = nullptr;
  const rocksdb::Status status = rocksdb::DB::Open(rocksdb::Options(), dir, &db);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return std::unique_ptr<rocksdb::DB>(db);
}

void RawPut(const std::string& dir, const std::string& key, const std::string& value) {
  std::unique_ptr<rocksdb::DB> db = OpenRaw(dir);
  ASSERT_NE(db, nullptr);
  rocksdb::WriteOptions options;
  options.sync = true;
  ASSERT_TRUE(db->Put(options, key, value).ok());
  ASSERT_TRUE(db->Close().ok());
}

std::string RawGet(const std::string& dir, const std::string& key) {
  std::unique_ptr<rocksdb::DB> db = OpenRaw(dir);
  std::string value;
  EXPECT_TRUE(db->Get(rocksdb::ReadOptions(), key, &value).ok());
  EXPECT_TRUE(db->Close().ok());
  return value;
}

class RocksDbFrameStoreTest : public ::testing::Test {
 protected:
  std::unique_ptr<FrameStore> Open() {
    absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenFrameStore("rocksdb:" + db_dir());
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
      ASSERT_THAT(store->Put(MakeTestFrame(i % 2 ? "odd" : "even", i, acquired_ns, 16, 16, i)),
                  IsOk());
    }
  }
  std::unique_ptr<FrameStore> store = Open();
  ASSERT_NE(store, nullptr);
  const std::vector<FrameSummary> list = store->List().value();
  ASSERT_EQ(list.size(), static_cast<std::size_t>(kFrames));
  for (std::size_t k = 0; k + 1 < list.size(); ++k) {
    EXPECT_GT(list[k].acquired_ns, list[k + 1].acquired_ns);
  }
  for (int i = 0; i < kFrames; ++i) {
    const std::string source = i % 2 ? "odd" : "even";
    const absl::StatusOr<core::RangeFrame> got = store->Get({source, static_cast<uint64_t>(i)});
    ASSERT_THAT(got, IsOk());
    const core::RangeFrame expected = MakeTestFrame(source, i, (i * 7) % kFrames * 1000, 16, 16, i);
    EXPECT_EQ(got->range_counts, expected.range_counts);
    EXPECT_EQ(got->reflectance, expected.reflectance);
    EXPECT_EQ(got->acquired_ns, expected.acquired_ns);
  }
  // Keys stored before the reopen are still duplicates.
  EXPECT_EQ(store->Put(MakeTestFrame("odd", 1, 7000, 16, 16, 1)).value_or(true), false);
}

TEST_F(RocksDbFrameStoreTest, FullSizeFrameSurvivesReopen) {
  const core::RangeFrame frame = MakeTestFrame("scanner", 1, 123, 256, 256, 3);
  {
    std::unique_ptr<FrameStore> store = Open();
    ASSERT_THAT(store->Put(frame), IsOk());
  }
  const absl::StatusOr<core::RangeFrame> got = Open()->Get({"scanner", 1});
  ASSERT_THAT(got, IsOk());
  EXPECT_EQ(got->range_counts, frame.range_counts);
}

TEST_F(RocksDbFrameStoreTest, GarbageUnderAKeyIsDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeTestFrame("s", 5, 10)), IsOk()); }
  RawPut(db_dir(), internal::RecordKey({"s", 5}), "definitely not a frame record");
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("s/5")));
}

TEST_F(RocksDbFrameStoreTest, FlippedPayloadBitIsDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeTestFrame("s", 5, 10)), IsOk()); }
  std::string record = RawGet(db_dir(), internal::RecordKey({"s", 5}));
  ASSERT_GT(record.size(), 100u);
  record[record.size() / 2] ^= 0x04;
  RawPut(db_dir(), internal::RecordKey({"s", 5}), record);
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("checksum")));
}

TEST_F(RocksDbFrameStoreTest, TruncatedRecordIsDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeTestFrame("s", 5, 10)), IsOk()); }
  const std::string record = RawGet(db_dir(), internal::RecordKey({"s", 5}));
  RawPut(db_dir(), internal::RecordKey({"s", 5}), record.substr(0, 8));
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss));
}

TEST_F(RocksDbFrameStoreTest, RecordOfAnotherKeyIsDataLoss) {
  {
    std::unique_ptr<FrameStore> store = Open();
    ASSERT_THAT(store->Put(MakeTestFrame("s", 5, 10)), IsOk());
    ASSERT_THAT(store->Put(MakeTestFrame("s", 6, 20)), IsOk());
  }
  RawPut(db_dir(), internal::RecordKey({"s", 5}), RawGet(db_dir(), internal::RecordKey({"s", 6})));
  EXPECT_THAT(Open()->Get({"s", 5}), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("s/6")));
}

TEST_F(RocksDbFrameStoreTest, CorruptIndexEntryFailsOpenWithDataLoss) {
  { ASSERT_THAT(Open()->Put(MakeTestFrame("s", 5, 10)), IsOk()); }
  RawPut(db_dir(), internal::IndexKey({"s", 5}), "xx");
  EXPECT_THAT(OpenFrameStore("rocksdb:" + db_dir()),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("s/5")));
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
