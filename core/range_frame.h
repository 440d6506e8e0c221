#ifndef LOCUS_CORE_RANGE_FRAME_H_
#define LOCUS_CORE_RANGE_FRAME_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "core/pose.h"
#include "core/scanner_model.h"

namespace locus::core {

inline constexpr int kLegCount = 6;

struct LegState {
  Eigen::Vector3d foot_in_body_m = Eigen::Vector3d::Zero();
  bool in_contact = false;
};

// The robot state the Perception Imaging Manager tags each frame with.
struct RobotState {
  Pose3 body_in_world = Pose3::Identity();
  std::array<LegState, kLegCount> legs;
};

// One acquisition from the scanner, tagged: the unit the bridge sends and the
// server stores. (source_id, frame_id) identifies it; re-sending is harmless.
struct RangeFrame {
  std::string source_id;
  uint64_t frame_id = 0;
  int64_t acquired_ns = 0;  // acquisition time, ns since the Unix epoch
  ScannerModel scanner;
  RangeConversion conversion;
  // rows * cols samples each, row-major, 12 bits used. Reflectance 0 means
  // no return.
  std::vector<uint16_t> range_counts;
  std::vector<uint16_t> reflectance;
  RobotState robot;
  Pose3 sensor_in_body = Pose3::Identity();   // the calibration
  Pose3 sensor_in_world = Pose3::Identity();  // body_in_world * sensor_in_body
  double sensor_temperature_c = 20.0;
};

// Tolerances within which sensor_in_world must equal
// body_in_world * sensor_in_body.
inline constexpr double kPoseAgreementTranslationM = 1e-3;
inline constexpr double kPoseAgreementRotationRad = 1e-4;

// Checks a frame's internal consistency: identity present, scanner and
// conversion valid, sample counts equal rows * cols, 12-bit samples, poses
// finite and rigid, and sensor_in_world agreeing with the composition.
// INVALID_ARGUMENT naming the (wire) field otherwise.
absl::Status ValidateRangeFrame(const RangeFrame& frame);

}  // namespace locus::core

#endif  // LOCUS_CORE_RANGE_FRAME_H_
