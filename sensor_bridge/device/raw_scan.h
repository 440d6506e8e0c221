#ifndef LOCUS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_H_
#define LOCUS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_H_

// One frame as a scanner's acquisition unit delivers it, before the bridge
// tags it with its source id and calibration.

#include <cstdint>
#include <vector>

#include "core/pose.h"
#include "core/range_frame.h"
#include "core/scanner_model.h"

namespace locus::device {

struct RawScan {
  uint64_t sequence = 0;    // the unit's frame counter, from 1: the frame id
  int64_t acquired_ns = 0;  // acquisition time, ns since the Unix epoch
  core::ScannerModel scanner;
  core::RangeConversion conversion;
  double sensor_temperature_c = 20.0;
  // The robot state the unit latched from the walking controller when the
  // acquisition was triggered (the end of a body move).
  core::Pose3 body_in_world = core::Pose3::Identity();
  std::vector<core::LegState> legs;
  // rows * cols each, row-major.
  std::vector<uint16_t> range_counts;
  std::vector<uint16_t> reflectance;
};

// What an acquisition unit would send for `frame` (an emulated scanner's
// frame from the simulator): its sequence = frame_id, time, scanner,
// conversion, temperature, body pose, legs and samples.
RawScan ScanFromFrame(const core::RangeFrame& frame);

}  // namespace locus::device

#endif  // LOCUS_SENSOR_BRIDGE_DEVICE_RAW_SCAN_H_
