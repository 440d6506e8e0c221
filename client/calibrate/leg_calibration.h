#ifndef LOCUS_CLIENT_CALIBRATE_LEG_CALIBRATION_H_
#define LOCUS_CLIENT_CALIBRATE_LEG_CALIBRATION_H_

// Scanner-to-body calibration from the legs (paper, section 3): command a
// leg's foot to positions in the field of view, find
// the foot in each frame's reflectance image (foot_detection.h), and fit
// sensor_in_body to the detected points and the positions the legs report
// (core/calibration_fit.h), outliers rejected.

#include <cstdint>
#include <functional>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "client/calibrate/foot_detection.h"
#include "core/calibration_fit.h"
#include "core/pose.h"
#include "core/range_frame.h"

namespace locus::calibrate {

struct CalibrationOptions {
  int positions = 60;              // foot positions commanded
  double encoder_noise_m = 0.005;  // one sigma per axis of the legs' reported positions
  uint64_t seed = 1;               // positions' order and the encoders' noise
  FootDetectorOptions detector;
  core::CalibrationFitOptions fit;
};

struct CalibrationRun {
  core::CalibrationFit fit;
  int commanded = 0;
  int detected = 0;  // frames in which the foot was found
};

// `count` foot positions in the body frame within the nominal mount's view:
// a box 1.3-2.5 m ahead, +-0.9 m across, 0.7-1.5 m below the body, drawn
// from `seed`.
std::vector<Eigen::Vector3d> CalibrationFootPositions(int count, uint64_t seed);

// The robot: moves the leg's foot to a position in the body frame and
// answers the scanner's frame `frame_id` taken there (in the simulator,
// sim::CalibrationRig::FrameWithFootAt).
using FootCommand =
    std::function<core::RangeFrame(const Eigen::Vector3d& foot_in_body_m, uint64_t frame_id)>;

// Runs the procedure. INVALID_ARGUMENT from the fit when too few feet were
// found or they lie on a line.
absl::StatusOr<CalibrationRun> CalibrateWithLeg(const FootCommand& move_foot_and_scan,
                                                const CalibrationOptions& options);

// `nominal` moved by up to `max_offset_m` along each axis and turned by up
// to `max_angle_rad` about each axis, drawn from `seed`: a mount as built.
core::Pose3 PerturbedMount(const core::Pose3& nominal, double max_offset_m, double max_angle_rad,
                           uint64_t seed);

}  // namespace locus::calibrate

#endif  // LOCUS_CLIENT_CALIBRATE_LEG_CALIBRATION_H_
