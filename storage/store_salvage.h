#ifndef LOCUS_STORAGE_STORE_SALVAGE_H_
#define LOCUS_STORAGE_STORE_SALVAGE_H_

// Checking and salvaging a damaged RocksDB frame store (`locus-store verify`
// and `locus-store repair`). Both read the store's write-ahead logs and table
// files directly (internal/wal_scan.h, internal/table_scan.h), so they work
// on a store RocksDB refuses to open, and check every index entry and record
// as Get and the open do. See storage/README.md.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "storage/frame_info.h"

namespace locus::storage {

// A frame and what is wrong with it.
struct FrameProblem {
  FrameKey key;
  std::string problem;
};

// What `VerifyRocksDbStore` found.
struct StoreCheck {
  std::string dir;
  // What opening the store (read-only, as the server would) answers.
  absl::Status open_status;
  // Frames whose newest record passes every check Get makes, by source id.
  std::map<std::string, uint64_t> ok_frames_by_source;
  uint64_t ok_frames = 0;
  // A record that is there but fails its checks (Get: DATA_LOSS).
  std::vector<FrameProblem> corrupt;
  // An index entry whose record is in no readable part of any file.
  std::vector<FrameProblem> unreadable;
  // A readable record whose index entry is missing or fails its checks
  // (the open fails; repair rebuilds the entry from the record).
  std::vector<FrameProblem> index_damaged;
  // Stretches of a file holding nothing readable: "FILE: offset N, M bytes:
  // reason (starting frame K)".
  std::vector<std::string> damaged_files;
  // A write a file ends inside of: a crash mid-write, never acknowledged;
  // the normal open drops it.
  std::vector<std::string> torn_writes;

  // True when the store opens and every frame and file is intact (a torn
  // last write does not count against it).
  bool healthy() const;
};

// Checks the store in `dir`: every index entry and record of every write-
// ahead log and table file, and whether it opens. NOT_FOUND when `dir` holds
// no store, UNAVAILABLE when another process has it open. Writes nothing.
// Not while this process has the store open.
absl::StatusOr<StoreCheck> VerifyRocksDbStore(const std::string& dir);

// What `RepairRocksDbStore` did.
struct StoreRepair {
  StoreCheck check;  // of the store as it was
  // False when the store was healthy: nothing was changed.
  bool rebuilt = false;
  uint64_t frames_kept = 0;
  // The frames that could not be kept: check.corrupt and check.unreadable.
  std::vector<FrameProblem> lost;
  // Where the damaged store's files now are (beside `dir`).
  std::string damaged_dir;
};

// Rebuilds a damaged store: writes every frame with a readable record into
// a new store, then moves the damaged directory aside to
// `dir`.damaged-YYYYMMDDTHHMMSSZ and puts the new store in its place (the
// original files are never deleted). A healthy store is left as it is.
// Errors as VerifyRocksDbStore, and those of writing the new store.
absl::StatusOr<StoreRepair> RepairRocksDbStore(const std::string& dir);

// Human-readable reports (the tool prints them).
std::string FormatStoreCheck(const StoreCheck& check);
std::string FormatStoreRepair(const StoreRepair& repair);

// The advice a refused open gives: the commands that report and salvage.
std::string SalvageAdvice(const std::string& dir);

}  // namespace locus::storage

#endif  // LOCUS_STORAGE_STORE_SALVAGE_H_
