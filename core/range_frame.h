#ifndef LOCUS_CORE_RANGE_FRAME_H_
#define LOCUS_CORE_RANGE_FRAME_H_

#include <cstdint>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/pose.h"
#include "core/scanner_model.h"

namespace locus::core {

// Legs a frame may carry: any robot, from a wheeled one (none) to a
// hexapod (6, the simulator's) and beyond, up to this many.
inline constexpr int kMaxLegCount = 16;
// A leg capsule thicker than this is no leg (the geometry is garbage).
inline constexpr double kMaxLegRadiusM = 1.0;

struct LegState {
  Eigen::Vector3d foot_in_body_m = Eigen::Vector3d::Zero();
  bool in_contact = false;
  // The leg's geometry for leg masking: the capsule of radius_m from the hip
  // to the foot. radius_m 0: the frame does not give it (the server's
  // configured geometry for this leg's index applies, if any).
  Eigen::Vector3d hip_in_body_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;

  bool has_geometry() const { return radius_m > 0.0; }
};

// The robot state the Perception Imaging Manager tags each frame with.
struct RobotState {
  Pose3 body_in_world = Pose3::Identity();
  // Any number of legs, 0 to kMaxLegCount, in the robot's own order.
  std::vector<LegState> legs;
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

// Physical ranges of a frame's tags (the wire contract quotes each).
// source_id: 1 to kMaxSourceIdLength characters, each a letter, a digit or
// one of "-_.:" (it names a device in logs, keys and file names).
inline constexpr std::size_t kMaxSourceIdLength = 128;
// A scanner or a foot farther than this from the body's origin along any
// axis is on no robot.
inline constexpr double kMaxOnBodyM = 100.0;
// Beyond these the sensor is broken or the field garbage (a rover's night
// on Mars is about -120 C).
inline constexpr double kMinSensorTemperatureC = -150.0;
inline constexpr double kMaxSensorTemperatureC = 150.0;

// OK for a source id as above; INVALID_ARGUMENT naming `field` otherwise.
absl::Status ValidateSourceId(absl::string_view source_id, absl::string_view field);

// Tolerances within which sensor_in_world must equal
// body_in_world * sensor_in_body.
inline constexpr double kPoseAgreementTranslationM = 1e-3;
inline constexpr double kPoseAgreementRotationRad = 1e-4;

// Checks what any frame must meet to be used: source_id present, scanner and
// conversion valid (their physical ranges included), sample counts equal
// rows * cols, 12-bit samples, poses valid (ValidatePose), feet and
// temperature finite (every leg's foot, hip and radius), and sensor_in_world agreeing with the
// composition. INVALID_ARGUMENT naming the wire field (core::FieldError) otherwise. Preprocessing
// and storage check this.
absl::Status ValidateRangeFrame(const RangeFrame& frame);

// ValidateRangeFrame, and the physical ranges of the tags a newly acquired
// frame carries: a valid source_id (ValidateSourceId), acquired_ns > 0,
// sensor_in_body and every foot within kMaxOnBodyM of the body, and the
// temperature in [kMinSensorTemperatureC, kMaxSensorTemperatureC], at most
// kMaxLegCount legs, each hip within kMaxOnBodyM and radius in [0, kMaxLegRadiusM]. The
// server checks this on ingest (proto::FrameFromProto); frames already
// stored are read back under ValidateRangeFrame alone.
absl::Status ValidateNewFrame(const RangeFrame& frame);

}  // namespace locus::core

#endif  // LOCUS_CORE_RANGE_FRAME_H_
