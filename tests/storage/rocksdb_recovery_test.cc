// What opening a RocksDB store does with damaged files: a torn last write
// (a crash mid-write) opens with every acknowledged frame; damage to
// acknowledged data (the write-ahead log, a table's index block) refuses to
// open, naming the store and the way to salvage it, instead of serving less.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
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
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr int kRows = 24;
constexpr int kCols = 40;

core::PreprocessedFrame Frame(uint64_t id) {
  return MakeStoredFrame("s", id, 1000 * static_cast<int64_t>(id), kRows, kCols,
                         static_cast<uint32_t>(id));
}

class RocksDbRecoveryTest : public ::testing::Test {
 protected:
  std::string dir() const { return dir_.path() + "/store"; }

  absl::StatusOr<std::unique_ptr<FrameStore>> Open() { return OpenRocksDbFrameStore(dir()); }

  // Stores frames [first, first + count) and closes the store.
  void PutFrames(uint64_t first, uint64_t count) {
    absl::StatusOr<std::unique_ptr<FrameStore>> store = Open();
    ASSERT_THAT(store, IsOk());
    for (uint64_t id = first; id < first + count; ++id) {
      ASSERT_THAT((*store)->Put(Frame(id)), IsOk());
    }
  }

  // Stores frames 0-11 and closes the store: the write-ahead log's size
  // once frames 0-10 were acknowledged, and its name.
  std::pair<uint64_t, std::string> PutTwelveFramesMeasuringTheLastWrite() {
    absl::StatusOr<std::unique_ptr<FrameStore>> store = Open();
    EXPECT_THAT(store, IsOk());
    if (!store.ok()) return {0, ""};
    for (uint64_t id = 0; id < 12; ++id) {
      if (id == 11) {
        const std::string wal = NewestWal(dir());
        return {FileBytes(wal), ((*store)->Put(Frame(id)).ok() ? wal : "")};
      }
      EXPECT_THAT((*store)->Put(Frame(id)), IsOk());
    }
    return {0, ""};
  }

  // Reopening replays the write-ahead log into table files.
  void MoveFramesIntoTables() {
    ASSERT_THAT(Open(), IsOk());
    ASSERT_FALSE(StoreFiles(dir(), ".sst").empty());
  }

  // The table file holding frame `id`'s record.
  std::string TableOf(uint64_t id) {
    for (const std::string& sst : StoreFiles(dir(), ".sst")) {
      if (FindInFile(sst, internal::RecordKey({"s", id})) != std::string::npos) return sst;
    }
    ADD_FAILURE() << "no table holds frame " << id;
    return "";
  }

  void ExpectFrames(FrameStore& store, uint64_t first, uint64_t count) {
    EXPECT_EQ(store.Usage().frames, count);
    for (uint64_t id = first; id < first + count; ++id) {
      const absl::StatusOr<core::PreprocessedFrame> got = store.Get({"s", id});
      ASSERT_THAT(got, IsOk()) << "frame " << id;
      ExpectSameFrame(*got, Frame(id));
    }
  }

  locus::testing::TempDir dir_;
};

TEST_F(RocksDbRecoveryTest, FlippedByteInTheWriteAheadLogRefusesToOpenNamingTheStoreAndRepair) {
  PutFrames(0, 12);
  const std::string wal = NewestWal(dir());
  FlipByte(wal, FileBytes(wal) / 20);
  EXPECT_THAT(Open(), StatusIs(absl::StatusCode::kDataLoss,
                               AllOf(HasSubstr(dir()), HasSubstr("write-ahead log"),
                                     HasSubstr("locus-store repair " + dir()))));
}

TEST_F(RocksDbRecoveryTest, FlippedByteInTheLastAcknowledgedWriteRefusesToOpen) {
  PutFrames(0, 12);
  const std::string wal = NewestWal(dir());
  FlipByte(wal, FileBytes(wal) - 100);
  EXPECT_THAT(Open(), StatusIs(absl::StatusCode::kDataLoss, HasSubstr(dir())));
}

TEST_F(RocksDbRecoveryTest, TornLastWriteOpensWithEveryAcknowledgedFrame) {
  const auto [acked_bytes, wal] = PutTwelveFramesMeasuringTheLastWrite();
  ASSERT_FALSE(wal.empty());
  // A crash halfway through writing frame 11: it was never acknowledged.
  testing::TruncateFile(wal, acked_bytes + (FileBytes(wal) - acked_bytes) / 2);
  absl::StatusOr<std::unique_ptr<FrameStore>> store = Open();
  ASSERT_THAT(store, IsOk());
  ExpectFrames(**store, 0, 11);
  EXPECT_THAT((*store)->Get({"s", 11}), StatusIs(absl::StatusCode::kNotFound));
}

TEST_F(RocksDbRecoveryTest, TornWriteHeaderOpensWithEveryAcknowledgedFrame) {
  const auto [acked_bytes, wal] = PutTwelveFramesMeasuringTheLastWrite();
  ASSERT_FALSE(wal.empty());
  // Only 3 bytes of the next write's 7-byte header reached the file.
  testing::TruncateFile(wal, acked_bytes + 3);
  absl::StatusOr<std::unique_ptr<FrameStore>> store = Open();
  ASSERT_THAT(store, IsOk());
  ExpectFrames(**store, 0, 11);
}

// A writer process killed with SIGKILL while storing full-size frames:
// whatever it was writing, every frame it had acknowledged is there after
// reopening.
TEST_F(RocksDbRecoveryTest, KillNineWhileWritingOpensWithEveryAcknowledgedFrame) {
  uint64_t next_id = 0;
  for (int round = 0; round < 3; ++round) {
    int acks[2];
    ASSERT_EQ(::pipe(acks), 0);
    const std::string store_dir = dir();
    const std::string first_id = std::to_string(next_id);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::dup2(acks[1], STDOUT_FILENO);
      ::close(acks[0]);
      ::execl(LOCUS_FRAME_WRITER_PATH, LOCUS_FRAME_WRITER_PATH, store_dir.c_str(), first_id.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(acks[1]);
    // Kill it a few frames in, a different number each round, while it is
    // busy writing the next one.
    const int kill_after = 3 + 2 * round;
    FILE* lines = ::fdopen(acks[0], "r");
    ASSERT_NE(lines, nullptr);
    unsigned long long acked = 0;
    int acked_frames = 0;
    while (acked_frames < kill_after && std::fscanf(lines, "%llu", &acked) == 1) ++acked_frames;
    ::usleep(1000 * round);
    ::kill(child, SIGKILL);
    int wait_status = 0;
    ASSERT_EQ(::waitpid(child, &wait_status, 0), child);
    std::fclose(lines);
    ASSERT_TRUE(WIFSIGNALED(wait_status)) << "writer exited with " << WEXITSTATUS(wait_status);
    ASSERT_EQ(acked_frames, kill_after);

    absl::StatusOr<std::unique_ptr<FrameStore>> store = Open();
    ASSERT_THAT(store, IsOk()) << "round " << round;
    for (uint64_t id = 0; id <= acked; ++id) {
      EXPECT_THAT((*store)->Get({"s", id}), IsOk()) << "round " << round << ", frame " << id;
    }
    next_id = (*store)->Usage().frames;
    ASSERT_GE(next_id, acked + 1);
  }
}

TEST_F(RocksDbRecoveryTest, DamagedTableIndexBlockRefusesToOpenNamingTheStoreAndRepair) {
  PutFrames(0, 200);
  MoveFramesIntoTables();
  const std::string sst = TableOf(0);
  const testing::BlockHandle index = testing::SstIndexBlock(sst);
  ASSERT_GT(index.size, 0u);
  FlipByte(sst, index.offset + index.size / 2);
  EXPECT_THAT(Open(), StatusIs(absl::StatusCode::kDataLoss,
                               AllOf(HasSubstr(dir()), HasSubstr("locus-store repair " + dir()))));
}

TEST_F(RocksDbRecoveryTest, CorruptRecordInATableIsDataLossForItsFrameAndTheOthersAreServed) {
  PutFrames(0, 20);
  MoveFramesIntoTables();
  const std::string sst = TableOf(7);
  FlipByte(sst, FindInFile(sst, internal::RecordKey({"s", 7})) + 2000);
  absl::StatusOr<std::unique_ptr<FrameStore>> store = Open();
  ASSERT_THAT(store, IsOk());
  EXPECT_THAT((*store)->Get({"s", 7}), StatusIs(absl::StatusCode::kDataLoss, HasSubstr("s/7")));
  for (uint64_t id = 0; id < 20; ++id) {
    if (id == 7) continue;
    EXPECT_THAT((*store)->Get({"s", id}), IsOk()) << "frame " << id;
  }
  EXPECT_EQ((*store)->List()->size(), 20u);
}

}  // namespace
}  // namespace locus::storage
