#include "storage/internal/record_format.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/plane_pool.h"
#include "core/range_pyramid.h"

namespace locus::storage::internal {
namespace {

// Arrays are copied as they lie in memory: the layout is little-endian.
static_assert(std::endian::native == std::endian::little, "the record format is little-endian");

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

uint32_t Crc32cTable(uint32_t crc, const char* data, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) {
    crc = kCrc32cTable[(crc ^ static_cast<uint8_t>(data[i])) & 0xFF] ^ (crc >> 8);
  }
  return crc;
}

#if defined(__x86_64__)
// A record is ~600 KB: the CPU's crc32 instruction checks it in tens of
// microseconds where the table takes over a millisecond.
__attribute__((target("sse4.2"))) uint32_t Crc32cSse42(uint32_t crc, const char* data,
                                                       std::size_t size) {
  uint64_t crc64 = crc;
  for (; size >= 8; size -= 8, data += 8) {
    uint64_t word;
    std::memcpy(&word, data, 8);
    crc64 = __builtin_ia32_crc32di(crc64, word);
  }
  uint32_t crc32 = static_cast<uint32_t>(crc64);
  for (; size > 0; --size, ++data)
    crc32 = __builtin_ia32_crc32qi(crc32, static_cast<uint8_t>(*data));
  return crc32;
}
#endif

// Appends fixed-width little-endian fields.
class Writer {
 public:
  explicit Writer(std::string* out) : out_(out) {}
  template <typename T>
  void Put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_->append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void PutBytes(const void* data, std::size_t size) {
    out_->append(static_cast<const char*>(data), size);
  }
  void PutString(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size()));
    out_->append(s);
  }
  void PutPose(const core::Pose3& pose) {
    // The rotation (row-major) and the translation: the last row is 0 0 0 1.
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) Put<double>(pose.matrix()(r, c));
    }
  }
  void PutVector(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) Put<double>(v[i]);
  }
  // 12-bit samples, two in three bytes (the first in the low 12 bits); an
  // odd last one in two bytes.
  void Put12Bit(const uint16_t* values, std::size_t count) {
    uint8_t* out = Grow(3 * (count / 2) + 2 * (count % 2));
    std::size_t i = 0;
    for (; i + 1 < count; i += 2, out += 3) {
      const uint32_t packed = uint32_t{values[i]} | (uint32_t{values[i + 1]} << 12);
      out[0] = static_cast<uint8_t>(packed);
      out[1] = static_cast<uint8_t>(packed >> 8);
      out[2] = static_cast<uint8_t>(packed >> 16);
    }
    if (i < count) std::memcpy(out, &values[i], sizeof(uint16_t));
  }
  // Values below 16, two a byte (the first in the low nibble).
  void Put4Bit(const uint8_t* values, std::size_t count) {
    uint8_t* out = Grow((count + 1) / 2);
    std::size_t i = 0;
    for (; i + 1 < count; i += 2) *out++ = static_cast<uint8_t>(values[i] | (values[i + 1] << 4));
    if (i < count) *out = values[i];
  }
  // Nonzero elements as set bits, LSB first.
  void PutBits(const uint8_t* values, std::size_t count) {
    uint8_t* out = Grow((count + 7) / 8);
    std::size_t i = 0;
    for (; i + 8 <= count; i += 8) {
      uint8_t byte = 0;
      for (std::size_t b = 0; b < 8; ++b) byte |= static_cast<uint8_t>((values[i + b] != 0) << b);
      *out++ = byte;
    }
    if (i < count) {
      uint8_t byte = 0;
      for (std::size_t b = 0; i + b < count; ++b)
        byte |= static_cast<uint8_t>((values[i + b] != 0) << b);
      *out = byte;
    }
  }

 private:
  // Extends the output by `size` bytes (one resize, not a call per byte)
  // and returns where they start.
  uint8_t* Grow(std::size_t size) {
    const std::size_t start = out_->size();
    out_->resize(start + size);
    return reinterpret_cast<uint8_t*>(out_->data() + start);
  }

  std::string* out_;
};

// Reads what Writer wrote; once a read runs past the end, every later read
// fails too and ok() is false.
class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  bool ok() const { return ok_; }
  std::size_t remaining() const { return bytes_.size() - offset_; }

  template <typename T>
  T Get() {
    T value{};
    GetBytes(&value, sizeof(T));
    return value;
  }
  void GetBytes(void* out, std::size_t size) {
    if (!ok_ || remaining() < size) {
      ok_ = false;
      return;
    }
    std::memcpy(out, bytes_.data() + offset_, size);
    offset_ += size;
  }
  std::string GetString() {
    const uint32_t size = Get<uint32_t>();
    if (!ok_ || remaining() < size) {
      ok_ = false;
      return {};
    }
    std::string s(bytes_.substr(offset_, size));
    offset_ += size;
    return s;
  }
  core::Pose3 GetPose() {
    core::Pose3 pose = core::Pose3::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = Get<double>();
    }
    return pose;
  }
  Eigen::Vector3d GetVector() {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = Get<double>();
    return v;
  }
  void Get12Bit(uint16_t* values, std::size_t count) {
    const std::size_t bytes = 3 * (count / 2) + 2 * (count % 2);
    if (!ok_ || remaining() < bytes) {
      ok_ = false;
      return;
    }
    const auto* in = reinterpret_cast<const uint8_t*>(bytes_.data() + offset_);
    std::size_t i = 0;
    for (; i + 1 < count; i += 2, in += 3) {
      const uint32_t packed = uint32_t{in[0]} | (uint32_t{in[1]} << 8) | (uint32_t{in[2]} << 16);
      values[i] = static_cast<uint16_t>(packed & 0xFFF);
      values[i + 1] = static_cast<uint16_t>(packed >> 12);
    }
    if (i < count) values[i] = static_cast<uint16_t>(in[0] | (in[1] << 8));
    offset_ += bytes;
  }
  void Get4Bit(uint8_t* values, std::size_t count) {
    const uint8_t* in = Take((count + 1) / 2);
    if (in == nullptr) return;
    std::size_t i = 0;
    for (; i + 1 < count; i += 2, ++in) {
      values[i] = *in & 0x0F;
      values[i + 1] = *in >> 4;
    }
    if (i < count) values[i] = *in & 0x0F;
  }
  void GetBits(uint8_t set_value, uint8_t* values, std::size_t count) {
    const uint8_t* in = Take((count + 7) / 8);
    if (in == nullptr) return;
    // Eight values a byte from a table of the 256 bytes' expansions, then
    // the last few bits.
    std::array<std::array<uint8_t, 8>, 256> expanded;
    for (int byte = 0; byte < 256; ++byte) {
      for (int b = 0; b < 8; ++b) expanded[byte][b] = (byte >> b) & 1 ? set_value : 0;
    }
    const std::size_t whole = count / 8;
    for (std::size_t byte = 0; byte < whole; ++byte) {
      std::memcpy(values + 8 * byte, expanded[in[byte]].data(), 8);
    }
    for (std::size_t i = 8 * whole; i < count; ++i) {
      values[i] = (in[whole] >> (i - 8 * whole)) & 1 ? set_value : 0;
    }
  }

 private:
  // The next `size` bytes, checked once for the whole run (not per byte);
  // nullptr (and !ok()) when they run past the end.
  const uint8_t* Take(std::size_t size) {
    if (!ok_ || remaining() < size) {
      ok_ = false;
      return nullptr;
    }
    const auto* start = reinterpret_cast<const uint8_t*>(bytes_.data() + offset_);
    offset_ += size;
    return start;
  }

  std::string_view bytes_;
  std::size_t offset_ = 0;
  bool ok_ = true;
};

std::string MakeKey(char tag, const FrameKey& key) {
  std::string out;
  out.reserve(1 + key.source_id.size() + 1 + 8);
  out.push_back(tag);
  out.append(key.source_id);
  out.push_back('\0');
  for (int i = 7; i >= 0; --i) out.push_back(static_cast<char>((key.frame_id >> (8 * i)) & 0xFF));
  return out;
}

void PutStats(const core::PreprocessStats& stats, Writer* w) {
  for (int value :
       {stats.no_return, stats.known_region_defects, stats.low_reflectance, stats.beyond_ambiguity,
        stats.robot_legs, stats.mixed_pixels, stats.edge_pixels, stats.quads_rejected_by_spread}) {
    w->Put<int32_t>(value);
  }
}

core::PreprocessStats GetStats(Reader* r) {
  core::PreprocessStats stats;
  for (int* value : {&stats.no_return, &stats.known_region_defects, &stats.low_reflectance,
                     &stats.beyond_ambiguity, &stats.robot_legs, &stats.mixed_pixels,
                     &stats.edge_pixels, &stats.quads_rejected_by_spread}) {
    *value = r->Get<int32_t>();
  }
  return stats;
}

// The bytes of a record's pixel data after its frame info (the layout
// EncodeFrameRecord writes): 12-bit counts and reflectance, float ranges,
// 4-bit reasons, edge bits, quad bits.
std::size_t PixelDataBytes(std::size_t pixels, std::size_t quads) {
  const std::size_t twelve_bit = 3 * (pixels / 2) + 2 * (pixels % 2);
  return 2 * twelve_bit + pixels * sizeof(float) + (pixels + 1) / 2 + (pixels + 7) / 8 +
         (quads + 7) / 8;
}

uint64_t ReadLe(std::string_view bytes, std::size_t offset, int width) {
  uint64_t value = 0;
  for (int i = width - 1; i >= 0; --i) {
    value = (value << 8) | static_cast<uint8_t>(bytes[offset + i]);
  }
  return value;
}

}  // namespace

uint32_t Crc32c(std::string_view data) {
#if defined(__x86_64__)
  static const bool has_sse42 = __builtin_cpu_supports("sse4.2");
  if (has_sse42) return Crc32cSse42(0xFFFFFFFFu, data.data(), data.size()) ^ 0xFFFFFFFFu;
#endif
  return Crc32cTable(0xFFFFFFFFu, data.data(), data.size()) ^ 0xFFFFFFFFu;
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

std::string EncodeFrameInfo(const FrameInfo& info) {
  std::string out;
  Writer w(&out);
  w.PutString(info.key.source_id);
  w.Put<uint64_t>(info.key.frame_id);
  w.Put<int64_t>(info.acquired_ns);
  w.Put<int32_t>(info.scanner.rows);
  w.Put<int32_t>(info.scanner.cols);
  w.Put<double>(info.scanner.azimuth_fov_rad);
  w.Put<double>(info.scanner.elevation_fov_rad);
  w.Put<double>(info.conversion.offset_m);
  w.Put<double>(info.conversion.scale_m_per_count);
  w.Put<double>(info.conversion.ambiguity_interval_m);
  w.Put<double>(info.conversion.range_stddev_m);
  w.PutPose(info.robot.body_in_world);
  // Frames are validated before they are stored: at most kMaxLegCount legs.
  w.Put<uint8_t>(static_cast<uint8_t>(info.robot.legs.size()));
  for (const core::LegState& leg : info.robot.legs) {
    w.PutVector(leg.foot_in_body_m);
    w.Put<uint8_t>(leg.in_contact ? 1 : 0);
    w.PutVector(leg.hip_in_body_m);
    w.Put<double>(leg.radius_m);
  }
  w.PutPose(info.sensor_in_body);
  w.PutPose(info.sensor_in_world);
  w.PutPose(info.world_in_sensor);
  w.Put<double>(info.sensor_temperature_c);
  w.Put<int32_t>(info.valid_pixels);
  w.PutVector(info.points_min_world_m);
  w.PutVector(info.points_max_world_m);
  PutStats(info.stats, &w);
  w.Put<int64_t>(info.received_ns);
  return out;
}

absl::StatusOr<FrameInfo> DecodeFrameInfo(std::string_view bytes, InfoLayout layout) {
  Reader r(bytes);
  FrameInfo info;
  info.key.source_id = r.GetString();
  info.key.frame_id = r.Get<uint64_t>();
  info.acquired_ns = r.Get<int64_t>();
  info.scanner.rows = r.Get<int32_t>();
  info.scanner.cols = r.Get<int32_t>();
  info.scanner.azimuth_fov_rad = r.Get<double>();
  info.scanner.elevation_fov_rad = r.Get<double>();
  info.conversion.offset_m = r.Get<double>();
  info.conversion.scale_m_per_count = r.Get<double>();
  info.conversion.ambiguity_interval_m = r.Get<double>();
  info.conversion.range_stddev_m = r.Get<double>();
  info.robot.body_in_world = r.GetPose();
  const int legs = layout.leg_list ? r.Get<uint8_t>() : kLegsBeforeLegLists;
  if (legs > core::kMaxLegCount) {
    return absl::DataLossError(
        absl::StrCat("frame info holds ", legs, " legs, more than ", core::kMaxLegCount));
  }
  info.robot.legs.resize(static_cast<std::size_t>(legs));
  for (core::LegState& leg : info.robot.legs) {
    leg.foot_in_body_m = r.GetVector();
    leg.in_contact = r.Get<uint8_t>() != 0;
    if (layout.leg_list) {
      leg.hip_in_body_m = r.GetVector();
      leg.radius_m = r.Get<double>();
    }
  }
  info.sensor_in_body = r.GetPose();
  info.sensor_in_world = r.GetPose();
  info.world_in_sensor = r.GetPose();
  info.sensor_temperature_c = r.Get<double>();
  info.valid_pixels = r.Get<int32_t>();
  info.points_min_world_m = r.GetVector();
  info.points_max_world_m = r.GetVector();
  info.stats = GetStats(&r);
  info.received_ns = layout.received_ns ? r.Get<int64_t>() : info.acquired_ns;
  if (!r.ok() || r.remaining() != 0) {
    return absl::DataLossError(absl::StrCat("frame info of ", bytes.size(), " bytes is malformed"));
  }
  return info;
}

absl::Status ValidateForStorage(const core::PreprocessedFrame& frame) {
  if (absl::Status valid = core::ValidateRangeFrame(frame.frame); !valid.ok()) return valid;
  const int rows = frame.frame.scanner.rows;
  const int cols = frame.frame.scanner.cols;
  const auto check = [](const cv::Mat& image, int want_rows, int want_cols, const char* name) {
    if (image.rows == want_rows && image.cols == want_cols) return absl::OkStatus();
    return absl::InvalidArgumentError(absl::StrCat(name, ": ", image.rows, " x ", image.cols,
                                                   ", expected ", want_rows, " x ", want_cols));
  };
  for (absl::Status status : {check(frame.range_m, rows, cols, "range_m"),
                              check(frame.invalid_reason, rows, cols, "invalid_reason"),
                              check(frame.edges, rows, cols, "edges"),
                              check(frame.quad_ok, rows - 1, cols - 1, "quad_ok")}) {
    if (!status.ok()) return status;
  }
  // Reasons are stored in 4 bits.
  double max_reason = 0.0;
  cv::minMaxLoc(frame.invalid_reason, nullptr, &max_reason);
  if (max_reason > 15) {
    return absl::InvalidArgumentError(
        absl::StrCat("invalid_reason: ", max_reason, " does not fit the record's 4 bits"));
  }
  return absl::OkStatus();
}

std::string EncodeFrameRecord(const core::PreprocessedFrame& frame, int64_t received_ns) {
  const core::RangeFrame& tags = frame.frame;
  const std::size_t rows = static_cast<std::size_t>(tags.scanner.rows);
  const std::size_t cols = static_cast<std::size_t>(tags.scanner.cols);
  const std::size_t pixels = rows * cols;
  const std::size_t quads = (rows - 1) * (cols - 1);
  FrameInfo frame_info = InfoOf(frame);
  frame_info.received_ns = received_ns;
  const std::string info = EncodeFrameInfo(frame_info);

  std::string record;
  record.reserve(kRecordHeaderBytes + 4 + info.size() + pixels * 7 + pixels / 8 + quads / 8 + 8);
  record.resize(kRecordHeaderBytes);
  Writer w(&record);
  w.Put<uint32_t>(static_cast<uint32_t>(info.size()));
  w.PutBytes(info.data(), info.size());
  w.Put12Bit(tags.range_counts.data(), pixels);
  w.Put12Bit(tags.reflectance.data(), pixels);
  // Mats of PreprocessFrame are continuous; a row at a time keeps any Mat right.
  for (std::size_t r = 0; r < rows; ++r) w.PutBytes(frame.range_m[r], cols * sizeof(float));
  const cv::Mat1b reasons =
      frame.invalid_reason.isContinuous() ? frame.invalid_reason : frame.invalid_reason.clone();
  w.Put4Bit(reasons.ptr<uint8_t>(), pixels);
  const cv::Mat1b edges = frame.edges.isContinuous() ? frame.edges : frame.edges.clone();
  w.PutBits(edges.ptr<uint8_t>(), pixels);
  const cv::Mat1b quad_ok = frame.quad_ok.isContinuous() ? frame.quad_ok : frame.quad_ok.clone();
  w.PutBits(quad_ok.ptr<uint8_t>(), quads);

  const uint32_t crc = Crc32c(std::string_view(record).substr(kRecordHeaderBytes));
  for (int i = 0; i < 4; ++i) {
    record[i] = static_cast<char>((kRecordMagic >> (8 * i)) & 0xFF);
    record[4 + i] = static_cast<char>((kRecordFormatVersion >> (8 * i)) & 0xFF);
    record[8 + i] = static_cast<char>((crc >> (8 * i)) & 0xFF);
  }
  return record;
}

absl::StatusOr<core::PreprocessedFrame> DecodeFrameRecord(std::string_view bytes,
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
  if (version != kRecordFormatVersion && version != kRecordFormatVersionBeforeLegLists &&
      version != kRecordFormatVersionBeforeReceiveTimes) {
    return absl::DataLossError(absl::StrCat(where, ": unknown format version ", version));
  }
  const std::string_view payload = bytes.substr(kRecordHeaderBytes);
  if (Crc32c(payload) != crc) {
    return absl::DataLossError(absl::StrCat(where, ": checksum mismatch"));
  }
  Reader r(payload);
  const uint32_t info_bytes = r.Get<uint32_t>();
  if (!r.ok() || r.remaining() < info_bytes) {
    return absl::DataLossError(absl::StrCat(where, ": truncated frame info"));
  }
  absl::StatusOr<FrameInfo> info =
      DecodeFrameInfo(payload.substr(4, info_bytes),
                      {.received_ns = version != kRecordFormatVersionBeforeReceiveTimes,
                       .leg_list = version == kRecordFormatVersion});
  if (!info.ok()) return absl::DataLossError(absl::StrCat(where, ": ", info.status().message()));
  if (info->key != expected) {
    return absl::DataLossError(absl::StrCat(where, ": holds frame ", KeyForMessage(info->key)));
  }
  Reader pixels_reader(payload.substr(4 + info_bytes));

  core::PreprocessedFrame frame;
  frame.frame = TagsOf(*info);
  core::RangeFrame& tags = frame.frame;
  if (absl::Status valid = tags.scanner.Validate(); !valid.ok()) {
    return absl::DataLossError(
        absl::StrCat(where, ": stored scanner is invalid: ", valid.message()));
  }
  const int rows = tags.scanner.rows;
  const int cols = tags.scanner.cols;
  const std::size_t pixels = static_cast<std::size_t>(rows) * cols;
  const std::size_t quads = static_cast<std::size_t>(rows - 1) * (cols - 1);
  // Checked before allocating: a damaged record claiming a 4096 x 4096
  // image would otherwise cost ~180 MB before the size check failed.
  if (pixels_reader.remaining() != PixelDataBytes(pixels, quads)) {
    return absl::DataLossError(absl::StrCat(
        where, ": pixel data of the wrong size for ", rows, " x ", cols, " (",
        pixels_reader.remaining(), " bytes, ", PixelDataBytes(pixels, quads), " expected)"));
  }
  tags.range_counts.resize(pixels);
  tags.reflectance.resize(pixels);
  pixels_reader.Get12Bit(tags.range_counts.data(), pixels);
  pixels_reader.Get12Bit(tags.reflectance.data(), pixels);
  // Decoded frames are cached and evicted all the time: their planes come
  // from the pool that recycles them (core/plane_pool.h).
  core::PlanePool* const planes = &core::PlanePool::Shared();
  frame.range_m = core::AllocateMat<float>(rows, cols, planes);
  pixels_reader.GetBytes(frame.range_m.ptr<float>(), pixels * sizeof(float));
  frame.invalid_reason = core::AllocateMat<uint8_t>(rows, cols, planes);
  pixels_reader.Get4Bit(frame.invalid_reason.ptr<uint8_t>(), pixels);
  frame.edges = core::AllocateMat<uint8_t>(rows, cols, planes);
  pixels_reader.GetBits(255, frame.edges.ptr<uint8_t>(), pixels);
  frame.quad_ok = core::AllocateMat<uint8_t>(rows - 1, cols - 1, planes);
  pixels_reader.GetBits(1, frame.quad_ok.ptr<uint8_t>(), quads);
  if (!pixels_reader.ok() || pixels_reader.remaining() != 0) {
    return absl::DataLossError(
        absl::StrCat(where, ": pixel data of the wrong size for ", rows, " x ", cols));
  }
  if (absl::Status valid = core::ValidateRangeFrame(tags); !valid.ok()) {
    return absl::DataLossError(absl::StrCat(where, ": stored frame is invalid: ", valid.message()));
  }
  frame.world_in_sensor = info->world_in_sensor;
  frame.valid_pixels = info->valid_pixels;
  frame.points_min_world_m = info->points_min_world_m;
  frame.points_max_world_m = info->points_max_world_m;
  frame.stats = info->stats;
  frame.range_pyramid = core::RangePyramid(frame.range_m, frame.quad_ok, planes);
  return frame;
}

std::string EncodeIndexValue(const FrameInfo& info, uint64_t record_bytes) {
  std::string out(8, '\0');
  Writer w(&out);
  w.Put<uint64_t>(record_bytes);
  const std::string encoded = EncodeFrameInfo(info);
  w.PutBytes(encoded.data(), encoded.size());
  const uint32_t crc = Crc32c(std::string_view(out).substr(8));
  std::memcpy(out.data(), &kIndexFormatVersion, 4);
  std::memcpy(out.data() + 4, &crc, 4);
  return out;
}

absl::StatusOr<FrameInfo> DecodeIndexValue(std::string_view bytes) {
  if (bytes.size() < 16) {
    return absl::DataLossError(
        absl::StrCat("index entry of ", bytes.size(), " bytes is too short"));
  }
  const uint32_t version = static_cast<uint32_t>(ReadLe(bytes, 0, 4));
  if (version != kIndexFormatVersion && version != kIndexFormatVersionBeforeLegLists &&
      version != kIndexFormatVersionBeforeReceiveTimes) {
    return absl::DataLossError(absl::StrCat("index entry of unknown version ", version));
  }
  if (Crc32c(bytes.substr(8)) != static_cast<uint32_t>(ReadLe(bytes, 4, 4))) {
    return absl::DataLossError("index entry checksum mismatch");
  }
  absl::StatusOr<FrameInfo> info = DecodeFrameInfo(
      bytes.substr(16), {.received_ns = version != kIndexFormatVersionBeforeReceiveTimes,
                         .leg_list = version == kIndexFormatVersion});
  if (!info.ok()) return info.status();
  info->stored_bytes = ReadLe(bytes, 8, 8);
  return info;
}

std::string KeyForMessage(const FrameKey& key) {
  return absl::StrCat(key.source_id, "/", key.frame_id);
}

}  // namespace locus::storage::internal
