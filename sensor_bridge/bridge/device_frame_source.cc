#include "sensor_bridge/bridge/device_frame_source.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/range_frame.h"

namespace locus::bridge {

absl::StatusOr<core::RangeFrame> FrameFromScan(device::RawScan scan,
                                               const DeviceSourceOptions& options) {
  core::RangeFrame frame;
  frame.source_id = options.source_id;
  frame.frame_id = scan.sequence;
  frame.acquired_ns = scan.acquired_ns;
  frame.scanner = scan.scanner;
  frame.conversion = scan.conversion;
  frame.range_counts = std::move(scan.range_counts);
  frame.reflectance = std::move(scan.reflectance);
  frame.robot.body_in_world = scan.body_in_world;
  if (absl::Status legs = AssignLegs(std::move(scan.legs), frame.robot, "the header's legs");
      !legs.ok()) {
    return legs;
  }
  frame.sensor_in_body = options.sensor_in_body;
  frame.sensor_in_world = scan.body_in_world * options.sensor_in_body;
  frame.sensor_temperature_c = scan.sensor_temperature_c;
  return frame;
}

absl::StatusOr<std::unique_ptr<DeviceFrameSource>> DeviceFrameSource::Create(
    std::unique_ptr<device::ScannerDriver> driver, DeviceSourceOptions options) {
  if (absl::Status id = core::ValidateSourceId(options.source_id, "--source-id"); !id.ok()) {
    return id;
  }
  if (options.max_frames < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-frames: must be >= 0, got ", options.max_frames));
  }
  return std::unique_ptr<DeviceFrameSource>(
      new DeviceFrameSource(std::move(driver), std::move(options)));
}

DeviceFrameSource::DeviceFrameSource(std::unique_ptr<device::ScannerDriver> driver,
                                     DeviceSourceOptions options)
    : driver_(std::move(driver)), options_(std::move(options)) {}

absl::StatusOr<std::optional<core::RangeFrame>> DeviceFrameSource::Next() {
  while (options_.max_frames == 0 || produced_ < options_.max_frames) {
    absl::StatusOr<device::RawScan> scan = driver_->NextScan();
    if (!scan.ok()) return scan.status();
    const uint64_t sequence = scan->sequence;
    absl::StatusOr<core::RangeFrame> frame = FrameFromScan(*std::move(scan), options_);
    absl::Status valid = frame.ok() ? core::ValidateNewFrame(*frame) : frame.status();
    if (!valid.ok()) {
      ++invalid_frames_;
      if (options_.on_invalid_frame) {
        options_.on_invalid_frame(absl::Status(
            valid.code(), absl::StrCat("scanner frame ", sequence, " dropped: ", valid.message())));
      }
      continue;
    }
    ++produced_;
    return std::optional<core::RangeFrame>(*std::move(frame));
  }
  return std::nullopt;
}

}  // namespace locus::bridge
