#include "sensor_bridge/device/raw_scan_format.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/scanner_model.h"

namespace locus::device {
namespace {

// Field offsets of the fixed header (sensor_bridge/README.md).
constexpr std::size_t kVersionAt = 4, kLegCountAt = 6, kHeaderBytesAt = 8, kPayloadBytesAt = 12,
                      kRowsAt = 16, kColsAt = 18, kAzimuthFovAt = 24, kElevationFovAt = 32,
                      kOffsetAt = 40, kScaleAt = 48, kAmbiguityAt = 56, kStddevAt = 64,
                      kAcquiredAt = 72, kSequenceAt = 80, kTemperatureAt = 88,
                      kBodyTranslationAt = 96, kBodyRotationAt = 120;
// Within a leg's record.
constexpr std::size_t kFootAt = 0, kContactAt = 24;
constexpr double kUnitQuaternionTolerance = 1e-6;

// Little-endian writing and reading of fixed-width fields.
class Writer {
 public:
  explicit Writer(std::size_t size) : bytes_(size, '\0') {}
  template <typename T>
  void Put(std::size_t at, T value) {
    uint64_t bits = 0;
    std::memcpy(&bits, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      bytes_[at + i] = static_cast<char>((bits >> (8 * i)) & 0xff);
    }
  }
  std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

template <typename T>
T Get(std::string_view bytes, std::size_t at) {
  uint64_t bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    bits |= uint64_t{static_cast<unsigned char>(bytes[at + i])} << (8 * i);
  }
  T value;
  std::memcpy(&value, &bits, sizeof(T));
  return value;
}

absl::Status Lie(absl::string_view what) {
  return absl::DataLossError(absl::StrCat("raw scanner frame: ", what));
}

std::size_t HeaderBytesFor(std::size_t legs) { return kFixedHeaderBytes + kLegBytes * legs; }
std::size_t PayloadBytesFor(std::size_t rows, std::size_t cols) { return 4 * rows * cols; }

absl::Status CheckFinite(double value, absl::string_view field) {
  if (std::isfinite(value)) return absl::OkStatus();
  return Lie(absl::StrCat(field, " is not finite"));
}

absl::StatusOr<core::Pose3> DecodeBodyPose(std::string_view header) {
  const Eigen::Vector3d t(Get<double>(header, kBodyTranslationAt),
                          Get<double>(header, kBodyTranslationAt + 8),
                          Get<double>(header, kBodyTranslationAt + 16));
  const Eigen::Quaterniond q(
      Get<double>(header, kBodyRotationAt), Get<double>(header, kBodyRotationAt + 8),
      Get<double>(header, kBodyRotationAt + 16), Get<double>(header, kBodyRotationAt + 24));
  if (!t.allFinite() || !q.coeffs().allFinite()) return Lie("body pose is not finite");
  if (std::abs(q.norm() - 1.0) > kUnitQuaternionTolerance) {
    return Lie(absl::StrCat("body rotation is not a unit quaternion (norm ", q.norm(), ")"));
  }
  return core::PoseFromTranslationQuaternion(t, q.normalized());
}

absl::StatusOr<std::vector<uint16_t>> DecodeSamples(std::string_view bytes, std::size_t count,
                                                    absl::string_view what) {
  std::vector<uint16_t> samples(count);
  for (std::size_t i = 0; i < count; ++i) {
    samples[i] = Get<uint16_t>(bytes, 2 * i);
    if (samples[i] > core::kMaxCounts12Bit) {
      return Lie(absl::StrCat(what, " sample ", i, " is ", samples[i], ", above 12 bits (4095)"));
    }
  }
  return samples;
}

}  // namespace

std::string EncodeRawScan(const RawScan& scan) {
  const std::size_t pixels = static_cast<std::size_t>(scan.scanner.rows) * scan.scanner.cols;
  if (scan.range_counts.size() != pixels || scan.reflectance.size() != pixels ||
      scan.legs.size() > static_cast<std::size_t>(kMaxRawLegs)) {
    std::fprintf(stderr, "EncodeRawScan: %zu x %zu samples for %zu pixels, %zu legs\n",
                 scan.range_counts.size(), scan.reflectance.size(), pixels, scan.legs.size());
    std::abort();
  }
  const std::size_t header_bytes = HeaderBytesFor(scan.legs.size());
  Writer out(header_bytes + PayloadBytesFor(scan.scanner.rows, scan.scanner.cols));
  for (std::size_t i = 0; i < 4; ++i) out.Put<char>(i, kRawScanMagic[i]);
  out.Put<uint16_t>(kVersionAt, kRawScanVersion);
  out.Put<uint16_t>(kLegCountAt, static_cast<uint16_t>(scan.legs.size()));
  out.Put<uint32_t>(kHeaderBytesAt, static_cast<uint32_t>(header_bytes));
  out.Put<uint32_t>(kPayloadBytesAt, static_cast<uint32_t>(4 * pixels));
  out.Put<uint16_t>(kRowsAt, static_cast<uint16_t>(scan.scanner.rows));
  out.Put<uint16_t>(kColsAt, static_cast<uint16_t>(scan.scanner.cols));
  out.Put<double>(kAzimuthFovAt, scan.scanner.azimuth_fov_rad);
  out.Put<double>(kElevationFovAt, scan.scanner.elevation_fov_rad);
  out.Put<double>(kOffsetAt, scan.conversion.offset_m);
  out.Put<double>(kScaleAt, scan.conversion.scale_m_per_count);
  out.Put<double>(kAmbiguityAt, scan.conversion.ambiguity_interval_m);
  out.Put<double>(kStddevAt, scan.conversion.range_stddev_m);
  out.Put<int64_t>(kAcquiredAt, scan.acquired_ns);
  out.Put<uint64_t>(kSequenceAt, scan.sequence);
  out.Put<double>(kTemperatureAt, scan.sensor_temperature_c);
  const Eigen::Vector3d t = scan.body_in_world.translation();
  Eigen::Quaterniond q(scan.body_in_world.linear());
  q.normalize();
  for (std::size_t i = 0; i < 3; ++i) out.Put<double>(kBodyTranslationAt + 8 * i, t[i]);
  const double rotation[4] = {q.w(), q.x(), q.y(), q.z()};
  for (std::size_t i = 0; i < 4; ++i) out.Put<double>(kBodyRotationAt + 8 * i, rotation[i]);
  for (std::size_t leg = 0; leg < scan.legs.size(); ++leg) {
    const std::size_t at = kFixedHeaderBytes + kLegBytes * leg;
    for (std::size_t i = 0; i < 3; ++i) {
      out.Put<double>(at + kFootAt + 8 * i, scan.legs[leg].foot_in_body_m[i]);
    }
    out.Put<uint8_t>(at + kContactAt, scan.legs[leg].in_contact ? 1 : 0);
  }
  for (std::size_t i = 0; i < pixels; ++i) {
    out.Put<uint16_t>(header_bytes + 2 * i, scan.range_counts[i]);
    out.Put<uint16_t>(header_bytes + 2 * (pixels + i), scan.reflectance[i]);
  }
  return out.Take();
}

absl::StatusOr<std::size_t> RawScanHeaderBytes(std::string_view fixed) {
  if (fixed.size() < kFixedHeaderBytes) {
    return Lie(
        absl::StrCat("header of ", fixed.size(), " bytes, shorter than ", kFixedHeaderBytes));
  }
  if (std::memcmp(fixed.data(), kRawScanMagic, 4) != 0) {
    return Lie("no \"LRSF\" magic (not a frame start: the stream is out of step)");
  }
  if (const uint16_t version = Get<uint16_t>(fixed, kVersionAt); version != kRawScanVersion) {
    return absl::FailedPreconditionError(absl::StrCat("raw scanner frame: format version ", version,
                                                      ", this driver reads ", kRawScanVersion));
  }
  const uint16_t legs = Get<uint16_t>(fixed, kLegCountAt);
  if (legs > kMaxRawLegs) return Lie(absl::StrCat("leg count ", legs, " exceeds ", kMaxRawLegs));
  const uint32_t header_bytes = Get<uint32_t>(fixed, kHeaderBytesAt);
  if (header_bytes != HeaderBytesFor(legs)) {
    return Lie(absl::StrCat("header size ", header_bytes, " bytes, but ", legs, " legs make it ",
                            HeaderBytesFor(legs)));
  }
  const uint16_t rows = Get<uint16_t>(fixed, kRowsAt), cols = Get<uint16_t>(fixed, kColsAt);
  for (const auto& [side, name] : {std::pair{rows, "rows"}, std::pair{cols, "cols"}}) {
    if (side < core::kMinImageSidePx || side > core::kMaxImageSidePx) {
      return Lie(absl::StrCat(name, " = ", side, ", outside [", core::kMinImageSidePx, ", ",
                              core::kMaxImageSidePx, "]"));
    }
  }
  if (const uint32_t payload = Get<uint32_t>(fixed, kPayloadBytesAt);
      payload != PayloadBytesFor(rows, cols)) {
    return Lie(absl::StrCat("payload size ", payload, " bytes, but ", rows, " x ", cols,
                            " pixels make it ", PayloadBytesFor(rows, cols)));
  }
  return static_cast<std::size_t>(header_bytes);
}

absl::StatusOr<RawScanHeader> DecodeRawScanHeader(std::string_view header) {
  absl::StatusOr<std::size_t> header_bytes = RawScanHeaderBytes(header);
  if (!header_bytes.ok()) return header_bytes.status();
  if (header.size() != *header_bytes) {
    return Lie(absl::StrCat("header of ", header.size(), " bytes, declared ", *header_bytes));
  }
  RawScanHeader out;
  out.header_bytes = *header_bytes;
  RawScan& scan = out.scan;
  scan.scanner.rows = Get<uint16_t>(header, kRowsAt);
  scan.scanner.cols = Get<uint16_t>(header, kColsAt);
  out.payload_bytes = PayloadBytesFor(scan.scanner.rows, scan.scanner.cols);
  scan.scanner.azimuth_fov_rad = Get<double>(header, kAzimuthFovAt);
  scan.scanner.elevation_fov_rad = Get<double>(header, kElevationFovAt);
  if (absl::Status valid = scan.scanner.Validate(); !valid.ok()) return Lie(valid.message());
  scan.conversion.offset_m = Get<double>(header, kOffsetAt);
  scan.conversion.scale_m_per_count = Get<double>(header, kScaleAt);
  scan.conversion.ambiguity_interval_m = Get<double>(header, kAmbiguityAt);
  scan.conversion.range_stddev_m = Get<double>(header, kStddevAt);
  if (absl::Status valid = scan.conversion.Validate(); !valid.ok()) return Lie(valid.message());
  scan.acquired_ns = Get<int64_t>(header, kAcquiredAt);
  scan.sequence = Get<uint64_t>(header, kSequenceAt);
  scan.sensor_temperature_c = Get<double>(header, kTemperatureAt);
  if (absl::Status finite = CheckFinite(scan.sensor_temperature_c, "sensor temperature");
      !finite.ok()) {
    return finite;
  }
  absl::StatusOr<core::Pose3> body = DecodeBodyPose(header);
  if (!body.ok()) return body.status();
  scan.body_in_world = *body;
  const std::size_t legs = Get<uint16_t>(header, kLegCountAt);
  scan.legs.resize(legs);
  for (std::size_t leg = 0; leg < legs; ++leg) {
    const std::size_t at = kFixedHeaderBytes + kLegBytes * leg;
    for (std::size_t i = 0; i < 3; ++i) {
      scan.legs[leg].foot_in_body_m[i] = Get<double>(header, at + kFootAt + 8 * i);
    }
    if (!scan.legs[leg].foot_in_body_m.allFinite()) {
      return Lie(absl::StrCat("leg ", leg, ": foot position is not finite"));
    }
    scan.legs[leg].in_contact = Get<uint8_t>(header, at + kContactAt) != 0;
  }
  return out;
}

absl::StatusOr<RawScan> DecodeRawScanPayload(RawScanHeader header, std::string_view payload) {
  if (payload.size() != header.payload_bytes) {
    return Lie(
        absl::StrCat("payload of ", payload.size(), " bytes, declared ", header.payload_bytes));
  }
  const std::size_t pixels = header.payload_bytes / 4;
  RawScan& scan = header.scan;
  absl::StatusOr<std::vector<uint16_t>> counts = DecodeSamples(payload, pixels, "range");
  if (!counts.ok()) return counts.status();
  absl::StatusOr<std::vector<uint16_t>> reflectance =
      DecodeSamples(payload.substr(2 * pixels), pixels, "reflectance");
  if (!reflectance.ok()) return reflectance.status();
  scan.range_counts = *std::move(counts);
  scan.reflectance = *std::move(reflectance);
  return std::move(scan);
}

absl::StatusOr<RawScan> DecodeRawScan(std::string_view bytes) {
  absl::StatusOr<std::size_t> header_bytes = RawScanHeaderBytes(bytes);
  if (!header_bytes.ok()) return header_bytes.status();
  if (bytes.size() < *header_bytes) {
    return Lie(
        absl::StrCat(bytes.size(), " bytes, shorter than the declared header of ", *header_bytes));
  }
  absl::StatusOr<RawScanHeader> header = DecodeRawScanHeader(bytes.substr(0, *header_bytes));
  if (!header.ok()) return header.status();
  return DecodeRawScanPayload(*std::move(header), bytes.substr(*header_bytes));
}

}  // namespace locus::device
