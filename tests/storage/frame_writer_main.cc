// storage_frame_writer DIR FIRST_ID: stores full-size frames FIRST_ID,
// FIRST_ID + 1, ... in the RocksDB store DIR until killed, writing each
// frame's id as a line to stdout once its Put has returned (acknowledged).
// The kill -9 recovery test runs it as a child process.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "storage/rocksdb_frame_store.h"
#include "tests/storage/stored_frames.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: storage_frame_writer DIR FIRST_ID\n");
    return 2;
  }
  absl::StatusOr<std::unique_ptr<locus::storage::FrameStore>> store =
      locus::storage::OpenRocksDbFrameStore(argv[1]);
  if (!store.ok()) {
    std::fprintf(stderr, "storage_frame_writer: %s\n", store.status().ToString().c_str());
    return 1;
  }
  for (uint64_t id = std::strtoull(argv[2], nullptr, 10);; ++id) {
    const auto put = (*store)->Put(
        locus::testing::MakeStoredFrame("s", id, 1000 * static_cast<int64_t>(id), 256, 256, 1));
    if (!put.ok()) {
      std::fprintf(stderr, "storage_frame_writer: %s\n", put.status().ToString().c_str());
      return 1;
    }
    std::printf("%llu\n", static_cast<unsigned long long>(id));
    std::fflush(stdout);
  }
}
