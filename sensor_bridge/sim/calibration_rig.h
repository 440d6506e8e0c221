#ifndef LOCUS_SENSOR_BRIDGE_SIM_CALIBRATION_RIG_H_
#define LOCUS_SENSOR_BRIDGE_SIM_CALIBRATION_RIG_H_

// The robot standing on level ground for scanner-to-body calibration
// (paper, section 3): it moves one leg's foot, which carries a bright
// spherical marker, to commanded positions in the body frame and takes a
// frame at each. The scanner sits where `true_sensor_in_body` says (the
// truth a calibration must recover); the frames are tagged with it too, so
// a calibration must ignore the tags and use the pixels.

#include <cstdint>
#include <memory>

#include "Eigen/Core"
#include "core/pose.h"
#include "core/range_frame.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/scanner_simulator.h"

namespace locus::sim {

struct CalibrationRigOptions {
  core::Pose3 true_sensor_in_body = DefaultSensorInBody();
  double body_height_m = 2.0;
  double range_noise_sigma_m = 0.10;
  int image_side_px = 256;
  double foot_marker_radius_m = 0.12;
  // The legs' capsule radius: a shin thinner than the marker, which still
  // hides a strip of it from the scanner.
  double leg_radius_m = 0.04;
  int leg = 0;  // the leg that moves
  uint64_t seed = 1;
};

class CalibrationRig {
 public:
  explicit CalibrationRig(const CalibrationRigOptions& options);

  // Frame `frame_id` with the leg's foot at `foot_in_body_m` (the other feet
  // on the ground behind their hips, out of view).
  core::RangeFrame FrameWithFootAt(const Eigen::Vector3d& foot_in_body_m, uint64_t frame_id) const;

  const CalibrationRigOptions& options() const { return options_; }

 private:
  CalibrationRigOptions options_;
  std::unique_ptr<HeightField> ground_;
  std::unique_ptr<ScannerSimulator> scanner_;
};

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_CALIBRATION_RIG_H_
