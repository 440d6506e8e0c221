#ifndef LOCUS_STORAGE_INTERNAL_RECORD_FORMAT_H_
#define LOCUS_STORAGE_INTERNAL_RECORD_FORMAT_H_

// The on-disk layout of a stored preprocessed frame (see storage/README.md).
//
// Keys (each bucket column family of the RocksDB store holds both kinds):
//   record: 'r' source_id '\0' frame_id (8 bytes, big-endian)
//   index:  'i' source_id '\0' frame_id (8 bytes, big-endian)
// Big-endian frame ids make one source's keys sort by frame id. The key is
// parsed from its end (the last 9 bytes), so source_id may hold any byte.
//
// Record value: a 12-byte header, then the payload.
//   [magic "LCF1" u32][format version u32][crc32c of payload u32]
//   payload: [info bytes u32][info][pixels]
//   info:    the FrameInfo fields (EncodeFrameInfo), pixels aside, the
//            receive time (i64 ns) last
//   pixels:  range_counts u12[n], reflectance u12[n], range_m f32[n],
//            invalid_reason u4[n], edges bit[n], quad_ok bit[(rows-1)(cols-1)]
//            (n = rows * cols, row-major; u12: two samples in 3 bytes, the
//            first in the low 12 bits, an odd last one in 2 bytes; u4: two a
//            byte, the first in the low nibble; bits packed LSB first, padded)
// Index value: [format version u32][crc32c of the rest u32]
//              [record bytes u64][info], so that opening the store loads every
//              frame's metadata without reading any pixel.
// Every integer and float is little-endian.

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/preprocessed_frame.h"
#include "storage/frame_info.h"

namespace locus::storage::internal {

// "LCF1" read as a little-endian u32.
inline constexpr uint32_t kRecordMagic = 0x3146434C;
// 1: a serialized locus.v1.Frame (raw counts); 2: the preprocessed frame;
// 3: the same with 12-bit samples and 4-bit rejection reasons; 4: the info
// ends with the receive time; 5: the info holds any number of legs (a u8
// count, then each leg's foot, contact, hip and radius) where 4 and 3 hold
// exactly six feet and contacts. Versions 3 to 5 are read (a version-3
// record reads back with its acquisition time as its receive time; a 3 or 4
// with six legs of no geometry).
inline constexpr uint32_t kRecordFormatVersion = 5;
inline constexpr uint32_t kRecordFormatVersionBeforeLegLists = 4;
inline constexpr uint32_t kRecordFormatVersionBeforeReceiveTimes = 3;
inline constexpr std::size_t kRecordHeaderBytes = 12;
// 4: the info holds any number of legs; 3 (read too): six legs, the receive
// time last; 2 (read too): six legs, without the receive time.
inline constexpr uint32_t kIndexFormatVersion = 4;
inline constexpr uint32_t kIndexFormatVersionBeforeLegLists = 3;
inline constexpr uint32_t kIndexFormatVersionBeforeReceiveTimes = 2;
// The legs of a record or index entry written before leg lists.
inline constexpr int kLegsBeforeLegLists = 6;

inline constexpr char kRecordTag = 'r';
inline constexpr char kIndexTag = 'i';

// CRC-32C (Castagnoli), as in iSCSI and RocksDB; crc32c("123456789") is
// 0xE3069283. Uses the SSE4.2 instruction when the CPU has it.
uint32_t Crc32c(std::string_view data);

std::string RecordKey(const FrameKey& key);
std::string IndexKey(const FrameKey& key);
// The frame key of an index or record key with the given tag; DATA_LOSS when
// the bytes are not such a key.
absl::StatusOr<FrameKey> ParseKey(std::string_view key, char tag);

// OK when `frame` can be stored: its tags pass core::ValidateRangeFrame
// (INVALID_ARGUMENT naming the field) and its images have the scanner's size
// (INVALID_ARGUMENT naming the image), with rejection reasons below 16.
absl::Status ValidateForStorage(const core::PreprocessedFrame& frame);

// Serializes a preprocessed frame the store took at `received_ns` (header +
// payload). The frame must be consistent (as PreprocessFrame makes it): mats
// of the image's size.
std::string EncodeFrameRecord(const core::PreprocessedFrame& frame, int64_t received_ns = 0);
// Decodes a record stored under `expected`, rebuilding the range pyramid.
// DATA_LOSS (naming the key) for a short record, a wrong magic, an unknown
// version, a checksum mismatch, a malformed or invalid payload, or a payload
// whose key differs.
absl::StatusOr<core::PreprocessedFrame> DecodeFrameRecord(std::string_view bytes,
                                                          const FrameKey& expected);

// The index entry of a frame whose record is `record_bytes` long.
std::string EncodeIndexValue(const FrameInfo& info, uint64_t record_bytes);
// The info of an index entry, stored_bytes set. DATA_LOSS for a value of the
// wrong size, version or checksum.
absl::StatusOr<FrameInfo> DecodeIndexValue(std::string_view bytes);

// The metadata part of a record (and of an index entry), received_ns last.
std::string EncodeFrameInfo(const FrameInfo& info);
// The layout of an info written by an older version.
struct InfoLayout {
  // false: before receive times were kept (received_ns := acquired_ns).
  bool received_ns = true;
  // false: before leg lists (exactly kLegsBeforeLegLists feet and contacts).
  bool leg_list = true;
};
absl::StatusOr<FrameInfo> DecodeFrameInfo(std::string_view bytes, InfoLayout layout = {});

// "source_id/frame_id", for messages.
std::string KeyForMessage(const FrameKey& key);

}  // namespace locus::storage::internal

#endif  // LOCUS_STORAGE_INTERNAL_RECORD_FORMAT_H_
