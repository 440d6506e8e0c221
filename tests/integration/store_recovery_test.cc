// The real locus-server and locus-store over a damaged store. A write-ahead
// log that lost acknowledged frames: the server refuses to start (exit 1,
// DATA_LOSS naming the store and the repair), verify reports it, repair
// rebuilds it, and the server then serves every readable frame. One frame's
// record damaged in a table: the server starts, names that frame when a map
// needs it and builds the map from the others; verify names it.

#include <signal.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "storage/internal/record_format.h"
#include "storage/rocksdb_frame_store.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/integration/walk_maps.h"
#include "tests/storage/store_files.h"
#include "tests/storage/stored_frames.h"
#include "tests/support/status_matchers.h"

namespace locus {
namespace {

using ::locus::testing::IsOk;
using ::testing::HasSubstr;

constexpr uint64_t kAckedFrames = 12;

class StoreRecovery : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    store_ = dir_ + "/store";
    log_ = dir_ + "/programs.log";
  }
  void TearDown() override { testing::KeepForALookIfFailed(dir_, log_, HasFailure()); }

  int Run(const std::string& program, const std::vector<std::string>& args) {
    const absl::StatusOr<int> code = testing::RunProgram(program, args, log_, absl::Seconds(60));
    EXPECT_THAT(code, IsOk());
    return code.ok() ? *code : -1;
  }

  std::vector<std::string> ServerArgs(const std::string& port_file) const {
    return {"--listen", "127.0.0.1:0", "--store", "rocksdb:" + store_, "--port_file", port_file};
  }

  std::string dir_;
  std::string store_;
  std::string log_;
};

TEST_F(StoreRecovery, ServerRefusesAWriteAheadLogThatLostAckedFramesUntilRepaired) {
  {
    absl::StatusOr<std::unique_ptr<storage::FrameStore>> store =
        storage::OpenRocksDbFrameStore(store_);
    ASSERT_THAT(store, IsOk());
    for (uint64_t id = 0; id < kAckedFrames; ++id) {
      ASSERT_THAT((*store)->Put(testing::MakeStoredFrame("s", id, 1000 * (id + 1))), IsOk());
    }
  }
  const std::string wal = testing::NewestWal(store_);
  testing::FlipByte(wal, testing::FileBytes(wal) / 20);

  const std::string refused_port = dir_ + "/port-refused";
  EXPECT_EQ(Run(LOCUS_SERVER_PATH, ServerArgs(refused_port)), 1);
  EXPECT_FALSE(std::filesystem::exists(refused_port)) << "the server listened";
  const std::string refusal = testing::ReadFile(log_);
  EXPECT_THAT(refusal, HasSubstr("DATA_LOSS"));
  EXPECT_THAT(refusal, HasSubstr("rocksdb:" + store_));
  EXPECT_THAT(refusal, HasSubstr("write-ahead log"));
  EXPECT_THAT(refusal, HasSubstr("locus-store repair " + store_));

  EXPECT_EQ(Run(LOCUS_STORE_PATH, {"verify", store_}), 1);
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("11 ok, 0 corrupt, 1 unreadable"));
  EXPECT_EQ(Run(LOCUS_STORE_PATH, {"repair", store_}), 0);
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("11 frames kept"));
  EXPECT_EQ(Run(LOCUS_STORE_PATH, {"verify", store_}), 0);

  const std::string port_file = dir_ + "/port";
  absl::StatusOr<testing::ChildProcess> server =
      testing::ChildProcess::Start(LOCUS_SERVER_PATH, ServerArgs(port_file), log_);
  ASSERT_THAT(server, IsOk());
  ASSERT_THAT(testing::WaitForPortFile(port_file, absl::Seconds(30)), IsOk());
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("11 stored frames listed"));
  server->Signal(SIGTERM);
  const absl::StatusOr<int> code = server->Wait(absl::Seconds(20));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 0);
}

TEST_F(StoreRecovery, ServerNamesACorruptRecordAndMapsOverEveryOtherFrame) {
  constexpr int kFrames = 6;
  const std::string source = "walk";
  int frames_seen = 0;
  {
    absl::StatusOr<testing::ServerProcess> server =
        testing::ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + store_, dir_, log_);
    ASSERT_THAT(server, IsOk());
    ASSERT_EQ(
        Run(LOCUS_BRIDGE_PATH,
            {"--server", server->address(), "--source", "sim", "--scenario", "obstacle-course",
             "--steps", std::to_string(kFrames), "--seed", "3", "--source_id", source}),
        0);
    const absl::StatusOr<client::ElevationMapReply> map =
        testing::RequestMap(server->address(), testing::GroundAheadOfTheWalk(6.0));
    ASSERT_THAT(map, IsOk());
    frames_seen = map->map.stats.images_examined;
    ASSERT_THAT(server->Stop(), ::testing::Eq(absl::StatusOr<int>(0)));
  }
  ASSERT_GE(frames_seen, 3) << "the map should see several frames of the walk";
  // Opening replays the log into tables; then one byte of frame 2's record
  // (its pixels) is flipped.
  ASSERT_THAT(storage::OpenRocksDbFrameStore(store_), IsOk());
  const std::string record_key = storage::internal::RecordKey({source, 2});
  std::string damaged_table;
  for (const std::string& sst : testing::StoreFiles(store_, ".sst")) {
    if (testing::FindInFile(sst, record_key) != std::string::npos) damaged_table = sst;
  }
  ASSERT_FALSE(damaged_table.empty());
  testing::FlipByte(damaged_table, testing::FindInFile(damaged_table, record_key) + 100'000);

  absl::StatusOr<testing::ServerProcess> server =
      testing::ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + store_, dir_, log_);
  ASSERT_THAT(server, IsOk());
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr(absl::StrCat(kFrames, " stored frames listed")));
  const absl::StatusOr<client::ElevationMapReply> map =
      testing::RequestMap(server->address(), testing::GroundAheadOfTheWalk(6.0));
  ASSERT_THAT(map, IsOk());
  std::printf("corrupt record: the map examined %d frames (%d before), %ld KNOWN cells\n",
              map->map.stats.images_examined, frames_seen,
              static_cast<long>(map->map.stats.cells_known));
  EXPECT_EQ(map->map.stats.images_examined, frames_seen - 1);
  EXPECT_GT(map->map.stats.cells_known, 0);
  const std::string printed = testing::ReadFile(log_);
  EXPECT_THAT(printed, HasSubstr("leaving frame walk/2 out"));
  EXPECT_THAT(printed, HasSubstr("DATA_LOSS"));
  // The server keeps serving.
  EXPECT_THAT(testing::RequestMap(server->address(), testing::GroundAheadOfTheWalk(6.0)), IsOk());
  ASSERT_THAT(server->Stop(), ::testing::Eq(absl::StatusOr<int>(0)));

  EXPECT_EQ(Run(LOCUS_STORE_PATH, {"verify", store_}), 1);
  const std::string report = testing::ReadFile(log_);
  EXPECT_THAT(report, HasSubstr(absl::StrCat(kFrames - 1, " ok, 1 corrupt, 0 unreadable")));
  EXPECT_THAT(report, HasSubstr("walk/2"));
}

}  // namespace
}  // namespace locus
