#ifndef LOCUS_SENSOR_BRIDGE_BRIDGE_DEVICE_FRAME_SOURCE_H_
#define LOCUS_SENSOR_BRIDGE_BRIDGE_DEVICE_FRAME_SOURCE_H_

// Images from the scanner: whole frames from a ScannerDriver, tagged with
// the source id and the scanner's calibration. The robot state (body pose,
// legs) is the one the acquisition unit latched at the trigger and sent in
// the frame's header; sensor_in_world = body_in_world * sensor_in_body.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/pose.h"
#include "sensor_bridge/bridge/frame_source.h"
#include "sensor_bridge/device/scanner_driver.h"

namespace locus::bridge {

struct DeviceSourceOptions {
  std::string source_id = "scanner";
  // The scanner's mount on the body (the calibration).
  core::Pose3 sensor_in_body = core::Pose3::Identity();
  // Frames to take before the source ends; 0: until the driver gives up.
  int64_t max_frames = 0;
  // Told of each frame that is whole but not valid (core::ValidateNewFrame:
  // a temperature out of range, acquired_ns 0, ...), which is dropped; may
  // be empty.
  std::function<void(const absl::Status&)> on_invalid_frame;
};

// The frame a raw scan makes: frame_id = the scan's sequence number, the
// scan's time, scanner, conversion, temperature and robot state, and the
// options' source id and calibration. Not validated beyond AssignLegs.
absl::StatusOr<core::RangeFrame> FrameFromScan(device::RawScan scan,
                                               const DeviceSourceOptions& options);

class DeviceFrameSource : public FrameSource {
 public:
  // `driver` non-null; INVALID_ARGUMENT naming --source-id for a bad id or
  // --max-frames for a negative count.
  static absl::StatusOr<std::unique_ptr<DeviceFrameSource>> Create(
      std::unique_ptr<device::ScannerDriver> driver, DeviceSourceOptions options);

  // The next valid frame (invalid ones are reported and skipped), nullopt
  // after max_frames; the driver's error when it gives up.
  absl::StatusOr<std::optional<core::RangeFrame>> Next() override;

  int64_t invalid_frames() const { return invalid_frames_; }

 private:
  DeviceFrameSource(std::unique_ptr<device::ScannerDriver> driver, DeviceSourceOptions options);

  std::unique_ptr<device::ScannerDriver> driver_;
  DeviceSourceOptions options_;
  int64_t produced_ = 0;
  int64_t invalid_frames_ = 0;
};

}  // namespace locus::bridge

#endif  // LOCUS_SENSOR_BRIDGE_BRIDGE_DEVICE_FRAME_SOURCE_H_
