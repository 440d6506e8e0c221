#ifndef LOCUS_TESTS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_TEST_UTIL_H_
#define LOCUS_TESTS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_TEST_UTIL_H_

// Small raw scanner frames with every field set, for the format and driver
// tests.

#include <cstdint>
#include <string>

#include "core/pose.h"
#include "sensor_bridge/device/raw_scan.h"
#include "sensor_bridge/device/raw_scan_format.h"

namespace locus::device::testing {

// rows x cols samples (counts 7 * i mod 4096, reflectance 4095 - that),
// `legs` legs, sequence `sequence`.
inline RawScan MakeRawScan(uint64_t sequence, int rows = 6, int cols = 5, int legs = 6) {
  RawScan scan;
  scan.sequence = sequence;
  scan.acquired_ns = 1'700'000'000'000'000'000 + static_cast<int64_t>(sequence);
  scan.scanner.rows = rows;
  scan.scanner.cols = cols;
  scan.conversion.offset_m = 0.25;
  scan.conversion.range_stddev_m = 0.02;
  scan.sensor_temperature_c = 31.5;
  scan.body_in_world =
      core::PoseFromTranslationRpy(Eigen::Vector3d(1.0, -2.0, 2.5), 0.01, -0.02, 0.3);
  for (int i = 0; i < legs; ++i) {
    core::LegState leg;
    leg.foot_in_body_m = Eigen::Vector3d(1.2 - i, i % 2 ? -1.0 : 1.0, -2.0);
    leg.in_contact = i != 3;
    scan.legs.push_back(leg);
  }
  for (int i = 0; i < rows * cols; ++i) {
    scan.range_counts.push_back(static_cast<uint16_t>((7 * i) % 4096));
    scan.reflectance.push_back(static_cast<uint16_t>(4095 - (7 * i) % 4096));
  }
  return scan;
}

// Little-endian field writes into an encoded frame, to make it lie.
template <typename T>
void Overwrite(std::string& bytes, std::size_t at, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    bytes[at + i] = static_cast<char>((static_cast<uint64_t>(value) >> (8 * i)) & 0xff);
  }
}

}  // namespace locus::device::testing

#endif  // LOCUS_TESTS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_TEST_UTIL_H_
