// libFuzzer target: the raw scanner format (sensor_bridge/device/
// raw_scan_format.h), the bytes a scanner's acquisition unit sends over TCP.
// Any input either decodes or is refused with a status; the incremental path
// (RawScanHeaderBytes, DecodeRawScanHeader, DecodeRawScanPayload: the TCP
// driver's) must agree with DecodeRawScan; a frame that decodes must encode
// to bytes that decode to the same samples, sizes, legs and tags (the body
// rotation within 1e-12: it passes through a rotation matrix).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "sensor_bridge/device/raw_scan_format.h"

namespace {

namespace device = locus::device;

[[noreturn]] void Fail(const char* what) {
  std::fprintf(stderr, "raw_scan_fuzzer: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const absl::StatusOr<device::RawScan> whole = device::DecodeRawScan(bytes);
  // The driver's way: the fixed header, the whole header, then the payload.
  absl::StatusOr<device::RawScan> stepwise = absl::DataLossError("short");
  if (const absl::StatusOr<std::size_t> header_bytes = device::RawScanHeaderBytes(bytes);
      header_bytes.ok() && bytes.size() >= *header_bytes) {
    absl::StatusOr<device::RawScanHeader> header =
        device::DecodeRawScanHeader(bytes.substr(0, *header_bytes));
    if (header.ok()) {
      stepwise = device::DecodeRawScanPayload(*header, bytes.substr(*header_bytes));
    }
  }
  if (whole.ok() != stepwise.ok()) Fail("DecodeRawScan and the stepwise decoding disagree");
  if (!whole.ok()) return 0;
  const std::string again = device::EncodeRawScan(*whole);
  const absl::StatusOr<device::RawScan> reread = device::DecodeRawScan(again);
  if (!reread.ok()) Fail("a decoded frame re-encodes to bytes that do not decode");
  const device::RawScan& a = *whole;
  const device::RawScan& b = *reread;
  if (a.range_counts != b.range_counts || a.reflectance != b.reflectance) {
    Fail("samples changed through encode/decode");
  }
  if (a.sequence != b.sequence || a.acquired_ns != b.acquired_ns ||
      a.scanner.rows != b.scanner.rows || a.scanner.cols != b.scanner.cols ||
      a.legs.size() != b.legs.size() || a.sensor_temperature_c != b.sensor_temperature_c) {
    Fail("tags changed through encode/decode");
  }
  for (std::size_t i = 0; i < a.legs.size(); ++i) {
    if (a.legs[i].foot_in_body_m != b.legs[i].foot_in_body_m ||
        a.legs[i].in_contact != b.legs[i].in_contact) {
      Fail("a leg changed through encode/decode");
    }
  }
  if (!a.body_in_world.isApprox(b.body_in_world, 1e-12) &&
      (a.body_in_world.matrix() - b.body_in_world.matrix()).norm() > 1e-12) {
    Fail("the body pose changed through encode/decode");
  }
  return 0;
}
