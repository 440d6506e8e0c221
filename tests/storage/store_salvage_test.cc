// locus-store verify and repair on damaged stores: the report names what is
// damaged, and the repaired store opens with every readable frame.

#include "storage/store_salvage.h"

#include <cstdint>
#include <filesystem>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/frame_store.h"
#include "storage/internal/record_format.h"
#include "storage/rocksdb_frame_store.h"
#include "tests/storage/store_files.h"
#include "tests/storage/stored_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::storage {
namespace {

using ::locus::testing::ExpectSameFrame;
using ::locus::testing::FileBytes;
using ::locus::testing::FindInFile;
using ::locus::testing::FlipByte;
using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::locus::testing::NewestWal;
using ::locus::testing::StatusIs;
using ::locus::testing::StoreFiles;
using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

core::PreprocessedFrame Frame(uint64_t id) {
  return MakeStoredFrame("s", id, 1000 * static_cast<int64_t>(id), 24, 40,
                         static_cast<uint32_t>(id));
}

MATCHER_P(IsFrame, id, "") { return arg.key == FrameKey{"s", static_cast<uint64_t>(id)}; }

class StoreSalvageTest : public ::testing::Test {
 protected:
  std::string dir() const { return dir_.path() + "/store"; }

  void PutFrames(uint64_t first, uint64_t count) {
    absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenRocksDbFrameStore(dir());
    ASSERT_THAT(store, IsOk());
    for (uint64_t id = first; id < first + count; ++id) {
      ASSERT_THAT((*store)->Put(Frame(id)), IsOk());
    }
  }

  // Reopening replays the write-ahead log into table files.
  void MoveFramesIntoTables() { ASSERT_THAT(OpenRocksDbFrameStore(dir()), IsOk()); }

  std::string TableOf(const std::string& key) {
    for (const std::string& sst : StoreFiles(dir(), ".sst")) {
      if (FindInFile(sst, key) != std::string::npos) return sst;
    }
    ADD_FAILURE() << "no table holds the key";
    return "";
  }

  // The repaired store opens and holds exactly `ids`, bit for bit.
  void ExpectRepairedStoreHolds(const std::vector<uint64_t>& ids) {
    absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenRocksDbFrameStore(dir());
    ASSERT_THAT(store, IsOk());
    EXPECT_EQ((*store)->Usage().frames, ids.size());
    for (uint64_t id : ids) {
      const absl::StatusOr<core::PreprocessedFrame> got = (*store)->Get({"s", id});
      ASSERT_THAT(got, IsOk()) << "frame " << id;
      ExpectSameFrame(*got, Frame(id));
    }
  }

  static std::vector<uint64_t> AllBut(uint64_t count, uint64_t lost) {
    std::vector<uint64_t> ids;
    for (uint64_t id = 0; id < count; ++id) {
      if (id != lost) ids.push_back(id);
    }
    return ids;
  }

  locus::testing::TempDir dir_;
};

TEST_F(StoreSalvageTest, VerifyOfAHealthyStoreFindsEveryFrameInTablesAndLogOk) {
  PutFrames(0, 20);
  MoveFramesIntoTables();
  PutFrames(20, 10);
  const absl::StatusOr<StoreCheck> check = VerifyRocksDbStore(dir());
  ASSERT_THAT(check, IsOk());
  EXPECT_TRUE(check->healthy()) << FormatStoreCheck(*check);
  EXPECT_THAT(check->open_status, IsOk());
  EXPECT_EQ(check->ok_frames, 30u);
  EXPECT_EQ(check->ok_frames_by_source.at("s"), 30u);
  EXPECT_THAT(check->corrupt, IsEmpty());
  EXPECT_THAT(check->unreadable, IsEmpty());
  EXPECT_THAT(check->index_damaged, IsEmpty());
  EXPECT_THAT(check->damaged_files, IsEmpty());
  EXPECT_THAT(FormatStoreCheck(*check), HasSubstr("30 ok, 0 corrupt, 0 unreadable"));
}

TEST_F(StoreSalvageTest, RepairOfAHealthyStoreChangesNothing) {
  PutFrames(0, 5);
  const absl::StatusOr<StoreRepair> repair = RepairRocksDbStore(dir());
  ASSERT_THAT(repair, IsOk());
  EXPECT_FALSE(repair->rebuilt);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_.path()),
                          std::filesystem::directory_iterator()),
            1);
  ExpectRepairedStoreHolds({0, 1, 2, 3, 4});
}

TEST_F(StoreSalvageTest, FlippedWalByteIsReportedAndRepairKeepsEveryOtherFrame) {
  PutFrames(0, 12);
  const std::string wal = NewestWal(dir());
  FlipByte(wal, FileBytes(wal) / 20);  // inside frame 0's write

  const absl::StatusOr<StoreCheck> check = VerifyRocksDbStore(dir());
  ASSERT_THAT(check, IsOk());
  EXPECT_FALSE(check->healthy());
  EXPECT_THAT(check->open_status, StatusIs(absl::StatusCode::kDataLoss));
  EXPECT_EQ(check->ok_frames, 11u);
  EXPECT_THAT(check->unreadable, ElementsAre(IsFrame(0)));
  ASSERT_EQ(check->damaged_files.size(), 1u);
  EXPECT_THAT(check->damaged_files[0], HasSubstr("checksum mismatch"));

  const absl::StatusOr<StoreRepair> repair = RepairRocksDbStore(dir());
  ASSERT_THAT(repair, IsOk());
  EXPECT_TRUE(repair->rebuilt);
  EXPECT_EQ(repair->frames_kept, 11u);
  EXPECT_THAT(repair->lost, ElementsAre(IsFrame(0)));
  EXPECT_THAT(FormatStoreRepair(*repair), HasSubstr("s/0"));
  // The damaged files are kept, untouched.
  ASSERT_TRUE(std::filesystem::exists(repair->damaged_dir));
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(repair->damaged_dir) /
                                      std::filesystem::path(wal).filename()));
  ExpectRepairedStoreHolds(AllBut(12, 0));
  const absl::StatusOr<StoreCheck> after = VerifyRocksDbStore(dir());
  ASSERT_THAT(after, IsOk());
  EXPECT_TRUE(after->healthy()) << FormatStoreCheck(*after);
}

TEST_F(StoreSalvageTest, DamagedMiddleOfAFullSizeFramesWriteNamesItsFrame) {
  {
    absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenRocksDbFrameStore(dir());
    ASSERT_THAT(store, IsOk());
    for (uint64_t id = 0; id < 3; ++id) {
      ASSERT_THAT((*store)->Put(MakeStoredFrame("s", id, 1000 * (id + 1), 256, 256, 1)), IsOk());
    }
  }
  // Frame 1's ~500 KB write spans 16 log blocks; damage one in its middle.
  const std::string wal = NewestWal(dir());
  FlipByte(wal, FileBytes(wal) / 2);
  const absl::StatusOr<StoreCheck> check = VerifyRocksDbStore(dir());
  ASSERT_THAT(check, IsOk());
  EXPECT_EQ(check->ok_frames, 2u);
  ASSERT_THAT(check->unreadable, ElementsAre(IsFrame(1)));
  EXPECT_THAT(check->unreadable[0].problem, Not(HasSubstr("damaged bytes")));
  ASSERT_EQ(check->damaged_files.size(), 1u);
  EXPECT_THAT(check->damaged_files[0], HasSubstr("starting frame s/1 (record))"));
}

TEST_F(StoreSalvageTest, TableScanResumesAfterADataBlockThatDoesNotParse) {
  PutFrames(0, 20);
  MoveFramesIntoTables();
  // The varint lengths just before frame 7's record key: its block no longer
  // parses, the blocks after it still do.
  const std::string key = internal::RecordKey({"s", 7});
  const std::string sst = TableOf(key);
  FlipByte(sst, FindInFile(sst, key) - 3, 0x7F);

  const absl::StatusOr<StoreCheck> check = VerifyRocksDbStore(dir());
  ASSERT_THAT(check, IsOk());
  EXPECT_EQ(check->ok_frames, 19u) << FormatStoreCheck(*check);
  EXPECT_THAT(check->unreadable, ElementsAre(IsFrame(7)));
  ASSERT_EQ(check->damaged_files.size(), 1u);
  EXPECT_THAT(check->damaged_files[0], HasSubstr("no readable data block"));

  const absl::StatusOr<StoreRepair> repair = RepairRocksDbStore(dir());
  ASSERT_THAT(repair, IsOk());
  EXPECT_THAT(repair->lost, ElementsAre(IsFrame(7)));
  ExpectRepairedStoreHolds(AllBut(20, 7));
}

TEST_F(StoreSalvageTest, DamagedTableIndexBlockLosesNoFrameInRepair) {
  PutFrames(0, 200);
  MoveFramesIntoTables();
  const std::string sst = TableOf(internal::RecordKey({"s", 0}));
  const testing::BlockHandle index = testing::SstIndexBlock(sst);
  FlipByte(sst, index.offset + index.size / 2);
  ASSERT_THAT(OpenRocksDbFrameStore(dir()), StatusIs(absl::StatusCode::kDataLoss));

  const absl::StatusOr<StoreCheck> check = VerifyRocksDbStore(dir());
  ASSERT_THAT(check, IsOk());
  EXPECT_FALSE(check->healthy());
  EXPECT_THAT(check->open_status, StatusIs(absl::StatusCode::kDataLoss, HasSubstr(".sst")));
  EXPECT_EQ(check->ok_frames, 200u);
  EXPECT_THAT(check->corrupt, IsEmpty());
  EXPECT_THAT(check->unreadable, IsEmpty());

  const absl::StatusOr<StoreRepair> repair = RepairRocksDbStore(dir());
  ASSERT_THAT(repair, IsOk());
  EXPECT_EQ(repair->frames_kept, 200u);
  EXPECT_THAT(repair->lost, IsEmpty());
  ExpectRepairedStoreHolds(AllBut(200, 200));
}

TEST_F(StoreSalvageTest, CorruptRecordInATableIsReportedAndLostAlone) {
  PutFrames(0, 20);
  MoveFramesIntoTables();
  const std::string key = internal::RecordKey({"s", 7});
  const std::string sst = TableOf(key);
  FlipByte(sst, FindInFile(sst, key) + 2000);

  const absl::StatusOr<StoreCheck> check = VerifyRocksDbStore(dir());
  ASSERT_THAT(check, IsOk());
  EXPECT_FALSE(check->healthy());
  EXPECT_THAT(check->open_status, IsOk());
  EXPECT_EQ(check->ok_frames, 19u);
  EXPECT_THAT(check->corrupt, ElementsAre(IsFrame(7)));

  const absl::StatusOr<StoreRepair> repair = RepairRocksDbStore(dir());
  ASSERT_THAT(repair, IsOk());
  EXPECT_EQ(repair->frames_kept, 19u);
  EXPECT_THAT(repair->lost, ElementsAre(IsFrame(7)));
  ExpectRepairedStoreHolds(AllBut(20, 7));
}

TEST_F(StoreSalvageTest, DamagedIndexEntryIsRebuiltFromItsRecord) {
  PutFrames(0, 20);
  MoveFramesIntoTables();
  // Frame 0's index entry starts its block with the whole key.
  const std::string key = internal::IndexKey({"s", 0});
  const std::string sst = TableOf(key);
  FlipByte(sst, FindInFile(sst, key) + key.size() + 8 + 30);
  ASSERT_THAT(OpenRocksDbFrameStore(dir()),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("locus-store repair")));

  const absl::StatusOr<StoreCheck> check = VerifyRocksDbStore(dir());
  ASSERT_THAT(check, IsOk());
  EXPECT_FALSE(check->healthy());
  EXPECT_EQ(check->ok_frames, 20u);
  EXPECT_THAT(check->index_damaged, ElementsAre(IsFrame(0)));

  const absl::StatusOr<StoreRepair> repair = RepairRocksDbStore(dir());
  ASSERT_THAT(repair, IsOk());
  EXPECT_EQ(repair->frames_kept, 20u);
  EXPECT_THAT(repair->lost, IsEmpty());
  ExpectRepairedStoreHolds(AllBut(20, 20));
}

TEST_F(StoreSalvageTest, DirectoryWithoutAStoreIsNotFound) {
  std::filesystem::create_directories(dir());
  EXPECT_THAT(VerifyRocksDbStore(dir()), StatusIs(absl::StatusCode::kNotFound, HasSubstr(dir())));
  EXPECT_THAT(RepairRocksDbStore(dir()), StatusIs(absl::StatusCode::kNotFound));
}

}  // namespace
}  // namespace locus::storage
