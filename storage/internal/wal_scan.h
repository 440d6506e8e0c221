#ifndef LOCUS_STORAGE_INTERNAL_WAL_SCAN_H_
#define LOCUS_STORAGE_INTERNAL_WAL_SCAN_H_

// Reads a RocksDB write-ahead log file without RocksDB, keeping every write
// whose fragments pass their checksums and reporting the rest, so that a
// damaged log can be described and salvaged (storage/README.md).
//
// The log format (RocksDB 7, log_format.h): 32 KiB blocks; each holds
// fragments [masked crc32c u32][length u16][type u8][payload], the checksum
// over the type byte and payload (recyclable types 5-8 carry a log number
// u32 after the type, inside the checksum). A write (a WriteBatch) is one
// FULL fragment or FIRST, MIDDLE..., LAST; fragments never cross a block
// boundary, and fewer than 7 bytes left in a block are zero padding.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace locus::storage::internal {

// One key written by a write the log holds in full.
struct WalWrite {
  uint64_t sequence = 0;
  uint32_t column_family = 0;
  bool is_delete = false;
  std::string_view key;
  std::string_view value;  // valid during the visit only
};

// Bytes of a log that hold no readable write.
struct WalDamage {
  uint64_t offset = 0;
  uint64_t bytes = 0;
  std::string reason;
  // Keys the damaged writes started with, read from their first fragment;
  // unverified when that fragment failed its checksum (the damage may lie in
  // the key itself).
  std::vector<std::string> keys;
  bool keys_unverified = false;
};

struct WalScan {
  // Damage in the log's acknowledged writes.
  std::vector<WalDamage> damage;
  // A last write the file ends inside of (a crash mid-write: never
  // acknowledged, since a Put returns only after its write is synced).
  std::optional<WalDamage> torn_tail;
};

// Scans the log file at `path`, calling `visit` for every key of every
// intact write, in log order. NOT_FOUND / UNAVAILABLE when the file cannot be
// read; UNIMPLEMENTED for a compressed log.
absl::StatusOr<WalScan> ScanWal(const std::string& path,
                                const std::function<void(const WalWrite&)>& visit);

// "offset N, M bytes: reason (held k1, k2)", for messages.
std::string DescribeWalDamage(const WalDamage& damage);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_WAL_SCAN_H_
