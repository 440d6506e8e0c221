#include "sensor_bridge/bridge/frame_log.h"

#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"

namespace locus::bridge {
namespace {

void PutU32(uint32_t value, char* out) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>((value >> (8 * i)) & 0xff);
}

uint32_t GetU32(const char* in) {
  uint32_t value = 0;
  for (int i = 0; i < 4; ++i) value |= uint32_t{static_cast<unsigned char>(in[i])} << (8 * i);
  return value;
}

std::string Varint(uint64_t value) {
  std::string out;
  while (value >= 0x80) {
    out.push_back(static_cast<char>((value & 0x7f) | 0x80));
    value >>= 7;
  }
  out.push_back(static_cast<char>(value));
  return out;
}

}  // namespace

absl::StatusOr<std::unique_ptr<FrameLogWriter>> FrameLogWriter::Create(const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  char header[kFrameLogHeaderBytes];
  std::memcpy(header, kFrameLogMagic, 4);
  PutU32(kFrameLogVersion, header + 4);
  out.write(header, sizeof(header));
  out.flush();
  if (!out) return absl::UnavailableError(absl::StrCat(path, ": cannot write the frame log"));
  return std::unique_ptr<FrameLogWriter>(new FrameLogWriter(path, std::move(out)));
}

FrameLogWriter::FrameLogWriter(std::string path, std::ofstream out)
    : path_(std::move(path)), out_(std::move(out)) {}

absl::Status FrameLogWriter::Append(const v1::Frame& frame) {
  std::string bytes;
  if (!frame.SerializeToString(&bytes)) {
    return absl::InternalError(
        absl::StrCat(path_, ": cannot serialize frame ", frame.source_id(), "/", frame.frame_id()));
  }
  const std::string length = Varint(bytes.size());
  out_.write(length.data(), static_cast<std::streamsize>(length.size()));
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out_.flush();
  if (!out_) {
    return absl::UnavailableError(absl::StrCat(path_, ": cannot write frame ", frame.source_id(),
                                               "/", frame.frame_id(), " to the frame log"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<FrameLogReader>> FrameLogReader::Open(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open the frame log"));
  char header[kFrameLogHeaderBytes];
  in.read(header, sizeof(header));
  if (in.gcount() != kFrameLogHeaderBytes || std::memcmp(header, kFrameLogMagic, 4) != 0) {
    return absl::DataLossError(
        absl::StrCat(path, ": not a frame log (no \"LCLG\" header; see sensor_bridge/README.md)"));
  }
  if (const uint32_t version = GetU32(header + 4); version != kFrameLogVersion) {
    return absl::FailedPreconditionError(absl::StrCat(path, ": frame log version ", version,
                                                      ", this bridge reads ", kFrameLogVersion));
  }
  return std::unique_ptr<FrameLogReader>(new FrameLogReader(path, std::move(in)));
}

FrameLogReader::FrameLogReader(std::string path, std::ifstream in)
    : path_(std::move(path)), in_(std::move(in)) {}

absl::StatusOr<std::optional<v1::Frame>> FrameLogReader::Next() {
  const auto damage = [this](absl::string_view what) {
    return absl::DataLossError(
        absl::StrCat(path_, ": record ", records_read_ + 1, " at offset ", offset_, ": ", what));
  };
  uint64_t length = 0;
  int length_bytes = 0;
  for (int shift = 0;; shift += 7) {
    const int byte = in_.get();
    if (byte == std::char_traits<char>::eof()) {
      if (length_bytes == 0) return std::optional<v1::Frame>();  // the end, between records
      return damage("cut short inside its length");
    }
    ++length_bytes;
    if (shift > 63) return damage("length is not a varint");
    length |= uint64_t{static_cast<unsigned char>(byte) & 0x7fu} << shift;
    if ((byte & 0x80) == 0) break;
  }
  if (length > kMaxFrameLogRecordBytes) {
    return damage(absl::StrCat("length ", length, " bytes exceeds ", kMaxFrameLogRecordBytes));
  }
  std::string bytes(length, '\0');
  in_.read(bytes.data(), static_cast<std::streamsize>(length));
  if (static_cast<uint64_t>(in_.gcount()) != length) {
    return damage(absl::StrCat("cut short: ", in_.gcount(), " of ", length, " bytes"));
  }
  v1::Frame frame;
  if (!frame.ParseFromString(bytes)) return damage("not a locus.v1.Frame");
  offset_ += length_bytes + length;
  ++records_read_;
  return std::optional<v1::Frame>(std::move(frame));
}

}  // namespace locus::bridge
