#include "storage/internal/table_scan.h"

#include <algorithm>
#include <map>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "storage/internal/byte_reading.h"

namespace locus::storage::internal {
namespace {

constexpr uint64_t kTableMagic = 0x88e241b785f4cff7ull;  // block-based table
constexpr std::size_t kFooterBytes = 53;                 // format_version >= 1
constexpr std::size_t kBlockTrailerBytes = 5;
constexpr std::size_t kInternalKeySuffixBytes = 8;
constexpr std::size_t kRestartInterval = 16;
constexpr uint8_t kTypeValue = 0x1;
constexpr uint8_t kNoCompression = 0x0;

struct ParsedEntry {
  std::string key;  // internal key
  std::string_view value;
  std::size_t offset = 0;  // of the entry, from the block start
};

struct ParsedBlock {
  std::vector<ParsedEntry> entries;
  std::size_t next = 0;  // the next block's offset in the file
};

// The footer's metaindex and index handles, or nullopt when the footer is
// not a block-based table's.
struct Footer {
  uint64_t metaindex_offset = 0, metaindex_size = 0, index_offset = 0;
};
std::optional<Footer> ReadFooter(std::string_view table) {
  if (table.size() < kFooterBytes) return std::nullopt;
  const std::string_view footer = table.substr(table.size() - kFooterBytes);
  if (LoadLe64(footer.data() + kFooterBytes - 8) != kTableMagic) return std::nullopt;
  ByteReader reader(footer.substr(1));  // after the checksum type
  const std::optional<uint64_t> metaindex_offset = reader.Varint();
  const std::optional<uint64_t> metaindex_size = reader.Varint();
  const std::optional<uint64_t> index_offset = reader.Varint();
  if (!metaindex_offset || !metaindex_size || !index_offset ||
      *index_offset > table.size() - kFooterBytes) {
    return std::nullopt;
  }
  return Footer{*metaindex_offset, *metaindex_size, *index_offset};
}

// The size of each meta block (a filter, the properties) by its offset, as
// the metaindex block names them; empty when it does not parse. The filter
// lies between the data blocks and the index, so the scan steps over it.
std::map<uint64_t, uint64_t> MetaBlocks(std::string_view table, const Footer& footer) {
  const uint64_t offset = footer.metaindex_offset, size = footer.metaindex_size;
  if (offset > table.size() || size > table.size() - offset || size < 4) return {};
  const std::string_view block = table.substr(offset, size);
  const uint32_t restarts = LoadLe32(block.data() + size - 4);
  if (restarts > (size - 4) / 4) return {};
  const std::size_t entries_end = size - 4 - 4 * std::size_t{restarts};
  ByteReader reader(block.substr(0, entries_end));
  std::map<uint64_t, uint64_t> blocks;
  while (reader.position() < entries_end) {
    const std::optional<uint64_t> shared = reader.Varint();
    const std::optional<uint64_t> unshared = reader.Varint();
    const std::optional<uint64_t> value_bytes = reader.Varint();
    if (!shared || !unshared || !value_bytes || !reader.Bytes(*unshared)) return {};
    const std::optional<std::string_view> value = reader.Bytes(*value_bytes);
    if (!value) return {};
    ByteReader handle(*value);
    const std::optional<uint64_t> block_offset = handle.Varint();
    const std::optional<uint64_t> block_size = handle.Varint();
    if (!block_offset || !block_size) return {};
    blocks[*block_offset] = *block_size;
  }
  return blocks;
}

// The data block starting at `start`, if the bytes there (up to `limit`)
// are one: entries until a key too short to be an internal key (the first
// restart offset, 0), then exactly the restart offsets the entries imply,
// their count, and an uncompressed trailer.
std::optional<ParsedBlock> ParseBlock(std::string_view table, std::size_t start,
                                      std::size_t limit) {
  const std::string_view block = table.substr(start, limit - start);
  ByteReader reader(block);
  ParsedBlock parsed;
  for (;;) {
    const std::size_t entry_offset = reader.position();
    const std::optional<uint64_t> shared = reader.Varint();
    const std::optional<uint64_t> unshared = reader.Varint();
    const std::optional<uint64_t> value_bytes = reader.Varint();
    if (!shared || !unshared || !value_bytes) return std::nullopt;
    if (*shared + *unshared < kInternalKeySuffixBytes) {
      parsed.next = entry_offset;  // the restart array
      break;
    }
    static const std::string kNone;
    const std::string& previous = parsed.entries.empty() ? kNone : parsed.entries.back().key;
    if (*shared > previous.size() || (parsed.entries.empty() && *shared != 0)) return std::nullopt;
    const std::optional<std::string_view> suffix = reader.Bytes(*unshared);
    const std::optional<std::string_view> value = reader.Bytes(*value_bytes);
    if (!suffix || !value) return std::nullopt;
    ParsedEntry entry;
    entry.key = previous.substr(0, *shared);
    entry.key.append(suffix->data(), suffix->size());
    entry.value = *value;
    entry.offset = entry_offset;
    parsed.entries.push_back(std::move(entry));
  }
  if (parsed.entries.empty()) return std::nullopt;
  const std::size_t restarts = (parsed.entries.size() + kRestartInterval - 1) / kRestartInterval;
  const std::size_t restarts_at = parsed.next;
  const std::size_t block_end = restarts_at + 4 * restarts + 4;
  if (block_end + kBlockTrailerBytes > block.size()) return std::nullopt;
  for (std::size_t r = 0; r < restarts; ++r) {
    if (LoadLe32(block.data() + restarts_at + 4 * r) !=
        parsed.entries[r * kRestartInterval].offset) {
      return std::nullopt;
    }
  }
  if (LoadLe32(block.data() + restarts_at + 4 * restarts) != restarts) return std::nullopt;
  if (static_cast<uint8_t>(block[block_end]) != kNoCompression) return std::nullopt;
  parsed.next = start + block_end + kBlockTrailerBytes;
  return parsed;
}

}  // namespace

absl::StatusOr<TableScan> ScanTable(const std::string& path,
                                    const std::function<void(const TableEntry&)>& visit) {
  LOCUS_ASSIGN_OR_RETURN(const std::string table, ReadWholeFile(path));
  TableScan scan;
  const std::optional<Footer> footer = ReadFooter(table);
  scan.footer_intact = footer.has_value();
  // The data blocks end at the index block.
  const std::size_t end = footer ? footer->index_offset : table.size();
  const std::map<uint64_t, uint64_t> meta_blocks =
      footer ? MetaBlocks(table, *footer) : std::map<uint64_t, uint64_t>{};
  std::optional<std::size_t> damage_start;
  const auto close_damage = [&](std::size_t at) {
    if (!damage_start.has_value()) return;
    scan.damage.push_back({*damage_start, at - *damage_start, "no readable data block"});
    damage_start.reset();
  };
  std::size_t pos = 0;
  while (pos < end) {
    if (const auto meta = meta_blocks.find(pos); meta != meta_blocks.end()) {
      close_damage(pos);
      pos += meta->second + kBlockTrailerBytes;
      continue;
    }
    std::optional<ParsedBlock> block = ParseBlock(table, pos, end);
    if (!block.has_value()) {
      // Resume at the next offset where a whole block parses.
      if (!damage_start.has_value()) damage_start = pos;
      ++pos;
      continue;
    }
    close_damage(pos);
    for (const ParsedEntry& entry : block->entries) {
      const std::string_view key(entry.key);
      const uint64_t packed = LoadLe64(key.data() + key.size() - kInternalKeySuffixBytes);
      TableEntry out;
      out.user_key = key.substr(0, key.size() - kInternalKeySuffixBytes);
      out.sequence = packed >> 8;
      out.is_value = (packed & 0xFF) == kTypeValue;
      out.value = entry.value;
      out.value_offset = static_cast<uint64_t>(entry.value.data() - table.data());
      visit(out);
    }
    pos = block->next;
  }
  close_damage(end);
  if (!scan.footer_intact) {
    scan.damage.push_back({table.size() < kFooterBytes ? 0 : table.size() - kFooterBytes,
                           std::min(table.size(), kFooterBytes), "not a table footer"});
  }
  return scan;
}

}  // namespace locus::storage::internal
