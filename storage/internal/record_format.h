#ifndef LOCUS_STORAGE_INTERNAL_RECORD_FORMAT_H_
#define LOCUS_STORAGE_INTERNAL_RECORD_FORMAT_H_

// The on-disk layout of the RocksDB frame store (see storage/README.md).
//
// Keys (one RocksDB key space, two tags):
//   record: 'r' source_id '\0' frame_id (8 bytes, big-endian)
//   index:  'i' source_id '\0' frame_id (8 bytes, big-endian)
// Big-endian frame ids make one source's keys sort by frame id. The key is
// parsed from its end (the last 9 bytes), so source_id may hold any byte.
//
// Record value: a 12-byte header, then the payload.
//   [magic "LCF1" u32][format version u32][crc32c of payload u32]  (little-endian)
//   payload: a serialized locus.v1.Frame
// Index value: [format version u32][acquired_ns i64] (little-endian), so that
// opening the store loads the index without reading any frame.

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/range_frame.h"
#include "storage/frame_store.h"

namespace locus::storage::internal {

// "LCF1" read as a little-endian u32.
inline constexpr uint32_t kRecordMagic = 0x3146434C;
inline constexpr uint32_t kRecordFormatVersion = 1;
inline constexpr std::size_t kRecordHeaderBytes = 12;
inline constexpr uint32_t kIndexFormatVersion = 1;
inline constexpr std::size_t kIndexValueBytes = 12;

inline constexpr char kRecordTag = 'r';
inline constexpr char kIndexTag = 'i';

// CRC-32C (Castagnoli), as in iSCSI and RocksDB; crc32c("123456789") is
// 0xE3069283.
uint32_t Crc32c(std::string_view data);

std::string RecordKey(const FrameKey& key);
std::string IndexKey(const FrameKey& key);
// The frame key of an index or record key with the given tag; DATA_LOSS when
// the bytes are not such a key.
absl::StatusOr<FrameKey> ParseKey(std::string_view key, char tag);

// Serializes a frame (header + locus.v1.Frame).
std::string EncodeFrameRecord(const core::RangeFrame& frame);
// Decodes a record stored under `expected`. DATA_LOSS (naming the key) for a
// short record, a wrong magic, an unknown version, a checksum mismatch, an
// unparsable or invalid payload, or a payload whose key differs.
absl::StatusOr<core::RangeFrame> DecodeFrameRecord(std::string_view bytes,
                                                   const FrameKey& expected);

std::string EncodeIndexValue(int64_t acquired_ns);
// DATA_LOSS for a value of the wrong size or version.
absl::StatusOr<int64_t> DecodeIndexValue(std::string_view bytes);

// "source_id/frame_id", for messages.
std::string KeyForMessage(const FrameKey& key);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_RECORD_FORMAT_H_
