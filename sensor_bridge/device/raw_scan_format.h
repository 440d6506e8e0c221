#ifndef LOCUS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_FORMAT_H_
#define LOCUS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_FORMAT_H_

// The raw frame format a scanner's acquisition unit sends over TCP, byte by
// byte in sensor_bridge/README.md ("The raw scanner format"). All fields
// little-endian; a frame is a header then its payload:
//
//   header  kFixedHeaderBytes + kLegBytes * leg_count bytes: magic "LRSF",
//           version, header and payload sizes, image size, fields of view,
//           range conversion, acquisition time, sequence number, sensor
//           temperature, body pose, legs
//   payload range counts then reflectance, rows * cols uint16 each
//
// Decoding checks every size against the others and against the physical
// limits before a byte of payload is read, so a header that lies is an
// error, never an allocation of its claimed size.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "sensor_bridge/device/raw_scan.h"

namespace locus::device {

inline constexpr char kRawScanMagic[4] = {'L', 'R', 'S', 'F'};
inline constexpr uint16_t kRawScanVersion = 1;
// The header up to the legs.
inline constexpr std::size_t kFixedHeaderBytes = 152;
inline constexpr std::size_t kLegBytes = 32;
inline constexpr int kMaxRawLegs = 64;

// What the header says about the frame that follows.
struct RawScanHeader {
  std::size_t header_bytes = 0;   // the whole header, legs included
  std::size_t payload_bytes = 0;  // 4 * rows * cols
  RawScan scan;                   // every field but the samples
};

// The whole frame, header and payload. `scan` must hold rows * cols samples
// of each kind (aborts otherwise) and at most kMaxRawLegs legs.
std::string EncodeRawScan(const RawScan& scan);

// The whole header's size from its first kFixedHeaderBytes bytes (`fixed`
// must hold at least those), so a reader knows how many more to read:
// DATA_LOSS when the magic is not "LRSF", FAILED_PRECONDITION for another
// version, DATA_LOSS when the leg count exceeds kMaxRawLegs, the image size
// is outside kMinImageSidePx..kMaxImageSidePx a side, or the declared header
// or payload size disagrees with them.
absl::StatusOr<std::size_t> RawScanHeaderBytes(std::string_view fixed);

// The whole header (`header` holds exactly RawScanHeaderBytes of it): the
// checks above, and DATA_LOSS for a field out of its range (the scanner's
// and conversion's Validate(), a rotation that is not a unit quaternion, a
// non-finite pose, foot or temperature).
absl::StatusOr<RawScanHeader> DecodeRawScanHeader(std::string_view header);

// The samples of a payload of header.payload_bytes bytes into header.scan:
// DATA_LOSS naming the first sample above 4095 (12 bits).
absl::StatusOr<RawScan> DecodeRawScanPayload(RawScanHeader header, std::string_view payload);

// A whole frame from one buffer (the fuzzer's entry and the tests'): the
// checks above, and DATA_LOSS when the buffer is shorter or longer than the
// sizes the header declares.
absl::StatusOr<RawScan> DecodeRawScan(std::string_view bytes);

}  // namespace locus::device

#endif  // LOCUS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_FORMAT_H_
