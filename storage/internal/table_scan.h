#ifndef LOCUS_STORAGE_INTERNAL_TABLE_SCAN_H_
#define LOCUS_STORAGE_INTERNAL_TABLE_SCAN_H_

// Reads the entries of a RocksDB block-based table file (.sst) without its
// index block, so that a table whose index (or one data block) is damaged
// still gives up every intact entry (storage/README.md).
//
// The store writes tables uncompressed, with the default data block layout
// (RocksDB 7, format_version 5): data blocks from offset 0, one after the
// other, each [entries][restart offsets u32 * R][R u32] followed by a 5-byte
// trailer (compression type, checksum); an entry is [shared varint]
// [non-shared varint][value length varint][key suffix][value], keys
// delta-encoded against the previous entry with a restart (shared 0) every
// 16 entries; a key is the user key then 8 bytes (sequence << 8 | type). The
// data blocks end where the footer's index block handle points. The scan
// walks the blocks by their structure; across a damaged stretch it resumes
// at the next offset where a whole block parses. Values are checked by the
// store's own checksums, not the blocks'.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace locus::storage::internal {

// One entry of a table.
struct TableEntry {
  std::string_view user_key;
  uint64_t sequence = 0;
  bool is_value = false;      // a put; otherwise a deletion or another kind
  std::string_view value;     // valid during the visit only
  uint64_t value_offset = 0;  // in the file
};

// Bytes of a table's data region that hold no readable block.
struct TableDamage {
  uint64_t offset = 0;
  uint64_t bytes = 0;
  std::string reason;
};

struct TableScan {
  std::vector<TableDamage> damage;
  bool footer_intact = true;  // false: the data region's end is a guess
};

// Scans the table file at `path`, calling `visit` for each entry of each
// intact data block in file order. NOT_FOUND / UNAVAILABLE when it cannot be
// read.
absl::StatusOr<TableScan> ScanTable(const std::string& path,
                                    const std::function<void(const TableEntry&)>& visit);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_TABLE_SCAN_H_
