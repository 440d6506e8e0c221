#include "sensor_bridge/device/raw_scan.h"

namespace locus::device {

RawScan ScanFromFrame(const core::RangeFrame& frame) {
  RawScan scan;
  scan.sequence = frame.frame_id;
  scan.acquired_ns = frame.acquired_ns;
  scan.scanner = frame.scanner;
  scan.conversion = frame.conversion;
  scan.sensor_temperature_c = frame.sensor_temperature_c;
  scan.body_in_world = frame.robot.body_in_world;
  scan.legs.assign(frame.robot.legs.begin(), frame.robot.legs.end());
  scan.range_counts = frame.range_counts;
  scan.reflectance = frame.reflectance;
  return scan;
}

}  // namespace locus::device
