// libFuzzer target: the store's record format (storage/internal/record_format).
// The first byte picks what the rest is:
//   bit 0 clear: a record payload; the target writes the header (magic,
//     version, CRC-32C) so the decoder gets past the checksum to the frame
//     info and pixels, as it would for a record written by a buggy encoder;
//   bit 0 set: a whole record value as read from disk, header included.
//   bit 1 set: besides, the bytes as an index value (header written the
//     same way unless bit 0 is set) and as store keys.
// A record that decodes must encode and decode again to the same bytes.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "storage/internal/record_format.h"

namespace {

using locus::storage::FrameKey;
namespace internal = locus::storage::internal;

void AppendLe32(uint32_t value, std::string* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

std::string WithRecordHeader(std::string_view payload) {
  std::string record;
  AppendLe32(internal::kRecordMagic, &record);
  AppendLe32(internal::kRecordFormatVersion, &record);
  AppendLe32(internal::Crc32c(payload), &record);
  record.append(payload);
  return record;
}

std::string WithIndexHeader(std::string_view rest) {
  std::string value;
  AppendLe32(internal::kIndexFormatVersion, &value);
  AppendLe32(internal::Crc32c(rest), &value);
  value.append(rest);
  return value;
}

// The key a record says it holds (the decoder refuses any other), or a
// made-up one when its info does not decode.
FrameKey ClaimedKey(std::string_view record) {
  const std::string_view payload =
      record.substr(std::min(record.size(), internal::kRecordHeaderBytes));
  if (payload.size() < 4) return {"fuzz", 1};
  uint32_t info_bytes = 0;
  for (int i = 3; i >= 0; --i) info_bytes = (info_bytes << 8) | static_cast<uint8_t>(payload[i]);
  if (payload.size() - 4 < info_bytes) return {"fuzz", 1};
  absl::StatusOr<locus::storage::FrameInfo> info =
      internal::DecodeFrameInfo(payload.substr(4, info_bytes));
  return info.ok() ? info->key : FrameKey{"fuzz", 1};
}

[[noreturn]] void Fail(const char* what, const absl::Status& status) {
  std::fprintf(stderr, "%s: %s\n", what, status.ToString().c_str());
  std::abort();
}

void DecodeRecord(const std::string& record) {
  const FrameKey key = ClaimedKey(record);
  absl::StatusOr<locus::core::PreprocessedFrame> frame = internal::DecodeFrameRecord(record, key);
  if (!frame.ok()) return;
  // Decoding normalises (padding bits, the contact flag); after one round
  // trip the bytes are a fixed point.
  const std::string encoded = internal::EncodeFrameRecord(*frame);
  absl::StatusOr<locus::core::PreprocessedFrame> again = internal::DecodeFrameRecord(encoded, key);
  if (!again.ok()) Fail("a re-encoded record does not decode", again.status());
  if (internal::EncodeFrameRecord(*again) != encoded) {
    Fail("encode(decode(record)) is not a fixed point", absl::OkStatus());
  }
}

void DecodeIndexAndKeys(std::string_view bytes, bool raw) {
  const std::string value = raw ? std::string(bytes) : WithIndexHeader(bytes);
  absl::StatusOr<locus::storage::FrameInfo> info = internal::DecodeIndexValue(value);
  if (info.ok()) {
    absl::StatusOr<locus::storage::FrameInfo> again =
        internal::DecodeIndexValue(internal::EncodeIndexValue(*info, info->stored_bytes));
    if (!again.ok()) Fail("a re-encoded index value does not decode", again.status());
  }
  for (const char tag : {internal::kRecordTag, internal::kIndexTag}) {
    absl::StatusOr<FrameKey> key = internal::ParseKey(bytes, tag);
    if (!key.ok()) continue;
    const std::string rebuilt =
        tag == internal::kRecordTag ? internal::RecordKey(*key) : internal::IndexKey(*key);
    if (rebuilt != bytes) Fail("a parsed key does not rebuild its bytes", absl::OkStatus());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const uint8_t mode = data[0];
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  const bool raw = (mode & 1) != 0;
  DecodeRecord(raw ? std::string(bytes) : WithRecordHeader(bytes));
  if ((mode & 2) != 0) DecodeIndexAndKeys(bytes, raw);
  return 0;
}
