#ifndef LOCUS_STORAGE_INTERNAL_STORE_CONTENTS_H_
#define LOCUS_STORAGE_INTERNAL_STORE_CONTENTS_H_

// Every frame a RocksDB store's files hold, read from the write-ahead logs
// and tables directly (wal_scan.h, table_scan.h), the newest version of each
// key winning as in RocksDB; and the damage met on the way.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/preprocessed_frame.h"
#include "storage/frame_info.h"

namespace locus::storage::internal {

// The newest version of a frame's record found.
struct FoundRecord {
  uint64_t sequence = 0;
  bool deleted = false;
  // OK, or why the record fails DecodeFrameRecord.
  absl::Status decoded;
  int64_t acquired_ns = 0;
  // Where its bytes are: a table file region, or (from a log, whose writes
  // are fragmented) the bytes themselves.
  std::string file;
  uint64_t offset = 0;
  uint64_t bytes = 0;
  std::shared_ptr<const std::string> log_bytes;
};

// The newest version of a frame's index entry found.
struct FoundIndexEntry {
  uint64_t sequence = 0;
  bool deleted = false;
  absl::Status decoded;
};

struct StoreContents {
  std::map<std::pair<std::string, uint64_t>, FoundRecord> records;
  std::map<std::pair<std::string, uint64_t>, FoundIndexEntry> index;
  std::vector<std::string> damaged_files;  // "FILE: offset N, M bytes: reason"
  std::vector<std::string> torn_writes;
  // Frames named by the start of a damaged write ("FILE: offset N"), their
  // keys unverified when `unverified`.
  struct DamagedWrite {
    FrameKey key;
    std::string where;
    bool unverified = false;
  };
  std::vector<DamagedWrite> damaged_writes;
};

// Reads every .log and .sst file of `dir`. Errors only when a file cannot
// be read at all (UNAVAILABLE naming it); damage inside files is reported in
// the contents.
absl::StatusOr<StoreContents> ReadStoreContents(const std::string& dir);

// The frame of a record found (decoded again from its bytes).
absl::StatusOr<core::PreprocessedFrame> LoadFoundRecord(const FrameKey& key,
                                                        const FoundRecord& record);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_STORE_CONTENTS_H_
