// Moving frames between a RocksDB store and the PostgreSQL database
// (storage/store_transfer.h, `locus-store export|import`): real stores, a
// real cluster (tests/support/test_postgres.h).

#include "storage/store_transfer.h"

#include <libpq-fe.h>

#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/frame_store.h"
#include "storage/internal/record_format.h"
#include "tests/storage/store_files.h"
#include "tests/storage/stored_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"
#include "tests/support/test_postgres.h"

namespace locus::storage {
namespace {

using ::locus::testing::ExpectSameFrame;
using ::locus::testing::FindInFile;
using ::locus::testing::FlipByte;
using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;
using ::locus::testing::StoreFiles;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr uint64_t kFrames = 12;
constexpr int64_t kReceivedNs = 1'700'000'000'000'000'000;

core::PreprocessedFrame Frame(uint64_t id) {
  return MakeStoredFrame("rover", id, 1000 * static_cast<int64_t>(id + 1), 24, 40,
                         static_cast<uint32_t>(id + 3));
}

MATCHER_P(IsFrame, id, "") { return arg.key == FrameKey{"rover", static_cast<uint64_t>(id)}; }

class StoreTransferTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto database = locus::testing::TestPostgres::NewSharedDatabase();
    ASSERT_THAT(database, IsOk());
    database_ = *std::move(database);
  }

  std::string rover() const { return "rocksdb:" + dir_.path() + "/rover"; }
  std::string database() const { return "postgres:" + database_->uri(); }

  // The rover's store: kFrames frames, each received a second after the
  // last, moved from the log into table files (where a flipped byte stays
  // in one record).
  void FillRover() {
    int64_t received_ns = kReceivedNs;
    FrameStoreOptions options;
    options.receive_clock = [&] { return received_ns += 1000; };
    auto store = OpenFrameStore(rover(), options);
    ASSERT_THAT(store, IsOk());
    for (uint64_t id = 0; id < kFrames; ++id) ASSERT_THAT((*store)->Put(Frame(id)), IsOk());
    store->reset();
    ASSERT_THAT(OpenFrameStore(rover()), IsOk());  // replays the log into tables
  }

  void Sql(const std::string& sql) {
    PGconn* conn = PQconnectdb(database_->uri().c_str());
    PGresult* result = PQexec(conn, sql.c_str());
    EXPECT_EQ(PQresultStatus(result), PGRES_COMMAND_OK) << sql << ": " << PQerrorMessage(conn);
    PQclear(result);
    PQfinish(conn);
  }

  // Both stores hold the same frames: the same index entries (receive time
  // and record size included) and records encoding to the same bytes.
  static void ExpectSameStores(const std::string& a_spec, const std::string& b_spec) {
    auto a = OpenFrameStore(a_spec);
    auto b = OpenFrameStore(b_spec);
    ASSERT_THAT(a, IsOk());
    ASSERT_THAT(b, IsOk());
    auto a_infos = (*a)->List();
    auto b_infos = (*b)->List();
    ASSERT_THAT(a_infos, IsOk());
    ASSERT_THAT(b_infos, IsOk());
    ASSERT_EQ(a_infos->size(), b_infos->size());
    for (std::size_t i = 0; i < a_infos->size(); ++i) {
      const FrameInfo& info = (*a_infos)[i];
      EXPECT_EQ(info.key, (*b_infos)[i].key);
      EXPECT_EQ(info.received_ns, (*b_infos)[i].received_ns) << info.key.frame_id;
      EXPECT_EQ(info.stored_bytes, (*b_infos)[i].stored_bytes) << info.key.frame_id;
      auto a_frame = (*a)->Get(info.key);
      auto b_frame = (*b)->Get(info.key);
      ASSERT_THAT(a_frame, IsOk());
      ASSERT_THAT(b_frame, IsOk());
      ExpectSameFrame(*a_frame, *b_frame);
      EXPECT_EQ(internal::EncodeFrameRecord(*a_frame, info.received_ns),
                internal::EncodeFrameRecord(*b_frame, info.received_ns));
    }
  }

  locus::testing::TempDir dir_;
  std::unique_ptr<locus::testing::TestPostgres::Database> database_;
};

TEST_F(StoreTransferTest, ExportThenImportGivesTheSameRecordsAndReceiveTimes) {
  FillRover();
  const auto exported = CopyStore(rover(), database());
  ASSERT_THAT(exported, IsOk());
  EXPECT_EQ(exported->listed, kFrames);
  EXPECT_EQ(exported->copied, kFrames);
  EXPECT_THAT(exported->failed, IsEmpty());
  ExpectSameStores(rover(), database());

  const std::string back = "rocksdb:" + dir_.path() + "/back";
  const auto imported = CopyStore(database(), back);
  ASSERT_THAT(imported, IsOk());
  EXPECT_EQ(imported->copied, kFrames);
  EXPECT_THAT(imported->failed, IsEmpty());
  ExpectSameStores(rover(), back);
  EXPECT_EQ(FormatStoreTransfer(*imported), "12 frames: 12 copied, 0 already present, 0 failed\n");
}

TEST_F(StoreTransferTest, ASecondExportCopiesNothingAndCountsEveryFrameAsPresent) {
  FillRover();
  ASSERT_THAT(CopyStore(rover(), database()), IsOk());
  const auto again = CopyStore(rover(), database());
  ASSERT_THAT(again, IsOk());
  EXPECT_EQ(again->copied, 0u);
  EXPECT_EQ(again->already_present, kFrames);
  EXPECT_TRUE(again->ok());
  auto store = OpenFrameStore(database());
  ASSERT_THAT(store, IsOk());
  EXPECT_EQ((*store)->Usage().frames, kFrames);
}

TEST_F(StoreTransferTest, AFlippedByteInARocksDbRecordIsReportedAndTheOtherFramesCopied) {
  FillRover();
  const std::string key = internal::RecordKey({"rover", 7});
  int flipped = 0;
  for (const std::string& sst : StoreFiles(dir_.path() + "/rover", ".sst")) {
    if (const std::size_t at = FindInFile(sst, key); at != std::string::npos) {
      FlipByte(sst, at + 2000);
      ++flipped;
    }
  }
  ASSERT_EQ(flipped, 1);

  std::vector<uint64_t> progress;
  const auto exported = CopyStore(rover(), database(), [&](const StoreTransfer& so_far) {
    progress.push_back(so_far.copied + so_far.already_present + so_far.failed.size());
  });
  ASSERT_THAT(exported, IsOk());
  EXPECT_EQ(exported->copied, kFrames - 1);
  ASSERT_THAT(exported->failed, ElementsAre(IsFrame(7)));
  EXPECT_THAT(exported->failed[0].problem, HasSubstr("reading it from the source"));
  EXPECT_THAT(FormatStoreTransfer(*exported),
              HasSubstr("12 frames: 11 copied, 0 already present, 1 failed\n  failed rover/7: "));
  EXPECT_EQ(progress.size(), kFrames);
  EXPECT_EQ(progress.back(), kFrames);

  auto store = OpenFrameStore(database());
  ASSERT_THAT(store, IsOk());
  EXPECT_EQ((*store)->Usage().frames, kFrames - 1);
  EXPECT_TRUE(absl::IsNotFound((*store)->Get({"rover", 7}).status()));
  ExpectSameFrame(*(*store)->Get({"rover", 8}), Frame(8));
}

TEST_F(StoreTransferTest, AFlippedByteInADatabaseRecordIsReportedAndTheOtherFramesImported) {
  FillRover();
  ASSERT_THAT(CopyStore(rover(), database()), IsOk());
  Sql("UPDATE locus_frames SET record = set_byte(record, 3000, get_byte(record, 3000) # 32)"
      " WHERE frame_id = 4");
  const std::string back = "rocksdb:" + dir_.path() + "/back";
  const auto imported = CopyStore(database(), back);
  ASSERT_THAT(imported, IsOk());
  EXPECT_EQ(imported->copied, kFrames - 1);
  ASSERT_THAT(imported->failed, ElementsAre(IsFrame(4)));
  EXPECT_THAT(imported->failed[0].problem, HasSubstr("DATA_LOSS"));
  auto store = OpenFrameStore(back);
  ASSERT_THAT(store, IsOk());
  EXPECT_EQ((*store)->Usage().frames, kFrames - 1);
}

TEST_F(StoreTransferTest, AnotherFrameUnderTheKeyInTheDestinationIsReportedAndKept) {
  FillRover();
  {
    auto store = OpenFrameStore(database());
    ASSERT_THAT(store, IsOk());
    core::PreprocessedFrame other = MakeStoredFrame("rover", 2, 3000, 24, 40, /*seed=*/99);
    ASSERT_THAT((*store)->Put(other), IsOk());
  }
  const auto exported = CopyStore(rover(), database());
  ASSERT_THAT(exported, IsOk());
  EXPECT_EQ(exported->copied, kFrames - 1);
  ASSERT_THAT(exported->failed, ElementsAre(IsFrame(2)));
  EXPECT_THAT(exported->failed[0].problem, HasSubstr("ALREADY_EXISTS"));
  auto store = OpenFrameStore(database());
  ASSERT_THAT(store, IsOk());
  ExpectSameFrame(*(*store)->Get({"rover", 2}), MakeStoredFrame("rover", 2, 3000, 24, 40, 99));
}

TEST_F(StoreTransferTest, AStoreThatCannotBeOpenedIsAnErrorNamingWhich) {
  const auto copied = CopyStore(database(), "rocksdb:");
  EXPECT_FALSE(copied.ok());
  EXPECT_THAT(copied.status().message(), HasSubstr("opening the destination"));
}

}  // namespace
}  // namespace locus::storage
