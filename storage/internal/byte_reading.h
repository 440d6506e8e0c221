#ifndef LOCUS_STORAGE_INTERNAL_BYTE_READING_H_
#define LOCUS_STORAGE_INTERNAL_BYTE_READING_H_

// Small readers shared by the scans of RocksDB's files (wal_scan, table_scan).

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace locus::storage::internal {

inline uint32_t LoadLe32(const char* bytes) {
  uint32_t value;
  std::memcpy(&value, bytes, sizeof(value));
  return value;  // the record format already requires a little-endian host
}

inline uint64_t LoadLe64(const char* bytes) {
  uint64_t value;
  std::memcpy(&value, bytes, sizeof(value));
  return value;
}

// Reads bytes, LEB128 varints and lengths from a buffer; every read is
// bounds-checked (nullopt past the end, or for a varint over 64 bits).
class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}

  std::optional<uint8_t> Byte() {
    if (pos_ >= bytes_.size()) return std::nullopt;
    return static_cast<uint8_t>(bytes_[pos_++]);
  }
  std::optional<uint64_t> Varint() {
    uint64_t value = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      const std::optional<uint8_t> byte = Byte();
      if (!byte.has_value()) return std::nullopt;
      value |= uint64_t{*byte & 0x7Fu} << shift;
      if ((*byte & 0x80u) == 0) return value;
    }
    return std::nullopt;
  }
  std::optional<std::string_view> Bytes(uint64_t size) {
    if (size > bytes_.size() - pos_) return std::nullopt;
    const std::string_view out = bytes_.substr(pos_, size);
    pos_ += size;
    return out;
  }
  std::size_t position() const { return pos_; }

 private:
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

// The whole file. NOT_FOUND when absent, UNAVAILABLE when unreadable; each
// message names the path.
absl::StatusOr<std::string> ReadWholeFile(const std::string& path);

// `bytes` bytes of the file from `offset`; DATA_LOSS when it is shorter.
absl::StatusOr<std::string> ReadFileRegion(const std::string& path, uint64_t offset,
                                           uint64_t bytes);

// A stored key for messages: "frame s/5 (record)" / "frame s/5 (index)", or
// "a key of N bytes" when it is neither.
std::string DescribeStoredKey(std::string_view key);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_BYTE_READING_H_
