#ifndef LOCUS_STORAGE_INTERNAL_OPEN_RECOVERY_H_
#define LOCUS_STORAGE_INTERNAL_OPEN_RECOVERY_H_

// What opening the RocksDB store checks before RocksDB replays its
// write-ahead logs: a log that ends inside a write (a crash mid-write, never
// acknowledged) is replayed without it, and reported; damage anywhere else
// in a log (acknowledged frames) refuses the open, naming the store, the
// damage and the way to salvage it (storage/README.md).

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace locus::storage::internal {

struct WalCheck {
  std::vector<std::string> damage;       // "000012.log: offset N, M bytes: reason"
  std::vector<std::string> torn_writes;  // the same, for incomplete last writes
};

// Scans every write-ahead log (*.log) of `dir`; a log that cannot be read
// counts as damaged.
WalCheck CheckWriteAheadLogs(const std::string& dir);

// DATA_LOSS naming `dir`: what is damaged (the logs' damage, else `cause`),
// that the store was not opened so that no acknowledged frame is dropped
// silently, and the commands that report and salvage.
absl::Status DamagedStoreError(const std::string& dir, const WalCheck& wal,
                               const absl::Status& cause);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_OPEN_RECOVERY_H_
