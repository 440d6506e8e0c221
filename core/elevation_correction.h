#ifndef LOCUS_CORE_ELEVATION_CORRECTION_H_
#define LOCUS_CORE_ELEVATION_CORRECTION_H_

// The closed-loop compensation's correction (core/elevation_compensation.h)
// applied to a stored frame at map time: delta_z is added to t_z of the
// frame's sensor_in_body, so its sensor sits delta_z higher along the body's
// z axis and every point it measured moves by
//   body_in_world.linear() * (0, 0, delta_z)
// in the world. Frames are stored as measured; each map applies the
// correction in force when it is built.

#include "Eigen/Core"
#include "core/preprocessed_frame.h"

namespace locus::core {

// The world-frame displacement of the frame's points under `delta_z_m`.
Eigen::Vector3d CorrectionShiftInWorld(const RangeFrame& frame, double delta_z_m);

// The frame with `delta_z_m` added to t_z of sensor_in_body: sensor_in_body,
// sensor_in_world, world_in_sensor and the valid points' world bounding box
// follow; pixels are shared (cv::Mat), the raw samples copied.
PreprocessedFrame WithElevationCorrection(const PreprocessedFrame& frame, double delta_z_m);

}  // namespace locus::core

#endif  // LOCUS_CORE_ELEVATION_CORRECTION_H_
