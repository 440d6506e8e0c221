// What reading one stored frame costs the RocksDB store. A time bucket is
// never compacted (storage/internal/rocksdb_database.cc), so it holds one L0
// file per memtable flush, every one spanning nearly the whole key range:
// without a per-file filter, a Get for an old frame reads and checksums the
// nearest ~600 KB record of every newer file first. Found in the soak
// (tests/bench/soak.cc): 1,520 frames of 38 walks, and a foothold map that
// loaded its 86 frames from the store took 3.9 s of server CPU.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "rocksdb/perf_context.h"
#include "rocksdb/perf_level.h"
#include "storage/frame_store.h"
#include "tests/storage/stored_frames.h"
#include "tests/storage/temp_dir.h"
#include "tests/support/status_matchers.h"

namespace locus::storage {
namespace {

using ::locus::testing::IsOk;
using ::locus::testing::MakeStoredFrame;

int SstFiles(const std::string& dir) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".sst") ++files;
  }
  return files;
}

TEST(RocksDbFrameReadCost, AFrameReadReadsItsOwnRecordHoweverManyFilesItsBucketHolds) {
  // Full-size frames, a millisecond apart (one bucket): about 13 to a file.
  constexpr int kFrames = 120;
  locus::testing::TempDir dir;
  const std::string db_dir = dir.path() + "/db";
  std::vector<FrameKey> keys;
  {
    absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenFrameStore("rocksdb:" + db_dir, {});
    ASSERT_THAT(store, IsOk());
    for (int i = 0; i < kFrames; ++i) {
      ASSERT_THAT((*store)->Put(MakeStoredFrame("walk", i, 1'000'000'000 + i * 1'000'000, 256, 256,
                                                static_cast<uint32_t>(i))),
                  IsOk());
      keys.push_back({"walk", static_cast<uint64_t>(i)});
    }
  }
  // Reopened, so that every frame is in a file, none in a memtable.
  absl::StatusOr<std::unique_ptr<FrameStore>> store = OpenFrameStore("rocksdb:" + db_dir, {});
  ASSERT_THAT(store, IsOk());
  ASSERT_GE(SstFiles(db_dir), 8) << "the bucket must hold many files for this to show anything";
  const StoreUsage usage = (*store)->Usage();
  const double record_bytes = static_cast<double>(usage.record_bytes) / usage.frames;

  rocksdb::SetPerfLevel(rocksdb::PerfLevel::kEnableCount);
  double most_read = 0.0, read = 0.0;
  for (const FrameKey& key : keys) {
    rocksdb::get_perf_context()->Reset();
    ASSERT_THAT((*store)->Get(key), IsOk());
    const double bytes = static_cast<double>(rocksdb::get_perf_context()->block_read_byte);
    most_read = std::max(most_read, bytes);
    read += bytes;
  }
  rocksdb::SetPerfLevel(rocksdb::PerfLevel::kDisable);
  std::printf("%d files; bytes read per Get, in records: mean %.3f, most %.3f\n", SstFiles(db_dir),
              read / kFrames / record_bytes, most_read / record_bytes);
  // Its own record, and at most a filter or index block besides.
  EXPECT_LE(most_read, 1.1 * record_bytes)
      << "the costliest Get read " << most_read / record_bytes << " records' bytes";
  EXPECT_LE(read / kFrames, 1.1 * record_bytes);
}

}  // namespace
}  // namespace locus::storage
