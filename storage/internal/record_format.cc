#include "storage/internal/record_format.h"

#include <array>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "locus/v1/frame.pb.h"
#include "proto/conversions.h"

namespace locus::storage::internal {
namespace {

constexpr std::array<uint32_t, 256> MakeCrc32cTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t crc = i;
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0x82F63B78u & (0u - (crc & 1u)));
    table[i] = crc;
  }
  return table;
}
constexpr std::array<uint32_t, 256> kCrc32cTable = MakeCrc32cTable();

void AppendU32Le(uint32_t value, std::string* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

void AppendU64Le(uint64_t value, std::string* out) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

uint64_t ReadLe(std::string_view bytes, std::size_t offset, int width) {
  uint64_t value = 0;
  for (int i = width - 1; i >= 0; --i) {
    value = (value << 8) | static_cast<uint8_t>(bytes[offset + i]);
  }
  return value;
}

std::string MakeKey(char tag, const FrameKey& key) {
  std::string out;
  out.reserve(1 + key.source_id.size() + 1 + 8);
  out.push_back(tag);
  out.append(key.source_id);
  out.push_back('\0');
  for (int i = 7; i >= 0; --i) out.push_back(static_cast<char>((key.frame_id >> (8 * i)) & 0xFF));
  return out;
}

}  // namespace

uint32_t Crc32c(std::string_view data) {
  uint32_t crc = 0xFFFFFFFFu;
  for (const char c : data) {
    crc = kCrc32cTable[(crc ^ static_cast<uint8_t>(c)) & 0xFF] ^ (crc >> 8);
  }
  return crc ^ 0xFFFFFFFFu;
}

std::string RecordKey(const FrameKey& key) { return MakeKey(kRecordTag, key); }
std::string IndexKey(const FrameKey& key) { return MakeKey(kIndexTag, key); }

absl::StatusOr<FrameKey> ParseKey(std::string_view key, char tag) {
  // tag + at least one source byte + '\0' + 8 id bytes.
  if (key.size() < 11 || key.front() != tag || key[key.size() - 9] != '\0') {
    return absl::DataLossError(absl::StrCat("malformed store key of ", key.size(), " bytes"));
  }
  FrameKey out;
  out.source_id = std::string(key.substr(1, key.size() - 10));
  for (std::size_t i = key.size() - 8; i < key.size(); ++i) {
    out.frame_id = (out.frame_id << 8) | static_cast<uint8_t>(key[i]);
  }
  return out;
}

std::string EncodeFrameRecord(const core::RangeFrame& frame) {
  v1::Frame wire;
  proto::FrameToProto(frame, &wire);
  std::string payload;
  wire.SerializeToString(&payload);
  std::string record;
  record.reserve(kRecordHeaderBytes + payload.size());
  AppendU32Le(kRecordMagic, &record);
  AppendU32Le(kRecordFormatVersion, &record);
  AppendU32Le(Crc32c(payload), &record);
  record.append(payload);
  return record;
}

absl::StatusOr<core::RangeFrame> DecodeFrameRecord(std::string_view bytes,
                                                   const FrameKey& expected) {
  const std::string where = absl::StrCat("record ", KeyForMessage(expected));
  if (bytes.size() < kRecordHeaderBytes) {
    return absl::DataLossError(
        absl::StrCat(where, ": ", bytes.size(), " bytes, shorter than the record header"));
  }
  const uint32_t magic = static_cast<uint32_t>(ReadLe(bytes, 0, 4));
  const uint32_t version = static_cast<uint32_t>(ReadLe(bytes, 4, 4));
  const uint32_t crc = static_cast<uint32_t>(ReadLe(bytes, 8, 4));
  if (magic != kRecordMagic) {
    return absl::DataLossError(absl::StrCat(where, ": bad magic (not an LCF1 record)"));
  }
  if (version != kRecordFormatVersion) {
    return absl::DataLossError(absl::StrCat(where, ": unknown format version ", version));
  }
  const std::string_view payload = bytes.substr(kRecordHeaderBytes);
  if (Crc32c(payload) != crc) {
    return absl::DataLossError(absl::StrCat(where, ": checksum mismatch"));
  }
  v1::Frame wire;
  if (!wire.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    return absl::DataLossError(absl::StrCat(where, ": payload is not a locus.v1.Frame"));
  }
  absl::StatusOr<core::RangeFrame> frame = proto::FrameFromProto(wire);
  if (!frame.ok()) {
    return absl::DataLossError(
        absl::StrCat(where, ": stored frame is invalid: ", frame.status().message()));
  }
  if (frame->source_id != expected.source_id || frame->frame_id != expected.frame_id) {
    return absl::DataLossError(
        absl::StrCat(where, ": holds frame ", KeyForMessage({frame->source_id, frame->frame_id})));
  }
  return frame;
}

std::string EncodeIndexValue(int64_t acquired_ns) {
  std::string out;
  out.reserve(kIndexValueBytes);
  AppendU32Le(kIndexFormatVersion, &out);
  AppendU64Le(static_cast<uint64_t>(acquired_ns), &out);
  return out;
}

absl::StatusOr<int64_t> DecodeIndexValue(std::string_view bytes) {
  if (bytes.size() != kIndexValueBytes) {
    return absl::DataLossError(
        absl::StrCat("index entry of ", bytes.size(), " bytes, expected ", kIndexValueBytes));
  }
  const uint32_t version = static_cast<uint32_t>(ReadLe(bytes, 0, 4));
  if (version != kIndexFormatVersion) {
    return absl::DataLossError(absl::StrCat("index entry of unknown version ", version));
  }
  return static_cast<int64_t>(ReadLe(bytes, 4, 8));
}

std::string KeyForMessage(const FrameKey& key) {
  return absl::StrCat(key.source_id, "/", key.frame_id);
}

}  // namespace locus::storage::internal
