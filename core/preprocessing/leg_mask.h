#ifndef LOCUS_CORE_PREPROCESSING_LEG_MASK_H_
#define LOCUS_CORE_PREPROCESSING_LEG_MASK_H_

#include <vector>

#include "Eigen/Core"
#include "core/range_frame.h"
#include "opencv2/core.hpp"

namespace locus::core {

// Stage 5 (paper section 4.2): the robot's own legs in view are not terrain.
// A leg is the capsule of radius radius_m around the segment from its hip
// (fixed in the body frame) to its foot (RobotState::legs[i].foot_in_body_m,
// from the frame's tags). The configured geometry: hip i is leg i's; a frame
// may carry more or fewer legs than it names.
struct LegGeometry {
  std::vector<Eigen::Vector3d> hip_in_body_m;
  double radius_m = 0.08;
};

// The simulated hexapod's legs (sensor_bridge/sim walk.h feet): hips 0.5 m
// out from the body axis at x = +1, 0, -1 m, at body height 0, in the order
// of RobotState::legs (front, middle, rear pairs, left then right).
LegGeometry HexapodLegGeometry();

// Which legs are masked: whatever legs the frame has. A leg whose tags carry
// its geometry (LegState::has_geometry) is masked with it, always; another
// is masked with the configured geometry of its index when `enabled` and
// the configuration names that index; any other leg is not masked (its
// geometry is unknown). A frame with no legs masks nothing.
struct LegMaskOptions {
  // Off by default: the configured geometry is one robot's, and a frame
  // without robot state (feet at the body origin) would mask a phantom leg.
  bool enabled = false;
  LegGeometry geometry = HexapodLegGeometry();
  // Rays passing within radius_m + margin_m + margin_px pixel footprints
  // (at the leg's distance) of a leg's axis are masked.
  double margin_m = 0.015;
  double margin_px = 1.0;
};

// Some leg of `frame` has a known geometry under `options`.
bool MasksAnyLeg(const LegMaskOptions& options, const RangeFrame& frame);

// rows x cols: 255 where a pixel's ray passes within the margin of a leg in
// front of the sensor.
cv::Mat1b LegMask(const LegMaskOptions& options, const RangeFrame& frame);

// Invalidates the still-valid pixels under LegMask; returns how many.
int RejectLegs(const LegMaskOptions& options, const RangeFrame& frame, cv::Mat1f* range_m,
               cv::Mat1b* invalid_reason);

}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSING_LEG_MASK_H_
