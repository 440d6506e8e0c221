#ifndef LOCUS_CORE_PREPROCESSED_FRAME_H_
#define LOCUS_CORE_PREPROCESSED_FRAME_H_

#include <cstdint>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/pose.h"
#include "core/range_frame.h"
#include "core/range_pyramid.h"
#include "opencv2/core.hpp"

namespace locus::core {

// Thresholds of the foundation preprocessing. (The Image Queue Manager issue
// extends this into the paper's full pipeline.)
struct PreprocessOptions {
  // Pixels whose reflectance is below this are invalid; 0 means no return.
  uint16_t min_reflectance = 1;
  // Four neighbouring pixels whose ranges spread by more than
  //   max(discontinuity_min_jump_m, discontinuity_relative_jump * range,
  //       discontinuity_noise_sigmas * range_stddev_m)
  // straddle a range discontinuity (an occluding edge), not a surface.
  double discontinuity_min_jump_m = 0.15;
  double discontinuity_relative_jump = 0.03;
  double discontinuity_noise_sigmas = 6.0;
};

// A frame ready for the Local Terrain Mapper: ranges in metres, the pixels
// that may be interpolated, and where the frame's valid points lie.
struct PreprocessedFrame {
  RangeFrame frame;
  Pose3 world_in_sensor = Pose3::Identity();
  // rows x cols, metres; NaN where the pixel is invalid.
  cv::Mat1f range_m;
  // (rows-1) x (cols-1): 1 where the quad of pixels (r, c)..(r+1, c+1) is four
  // valid pixels with no discontinuity across it, so bilinear interpolation
  // there samples one surface; 0 otherwise.
  cv::Mat1b quad_ok;
  // rows x cols: 255 where a pixel touches a range discontinuity.
  cv::Mat1b edges;
  // Block minima of the interpolable ranges, for skipping free space.
  RangePyramid range_pyramid;
  int valid_pixels = 0;
  // World-frame bounding box of the valid pixels' points (metres); empty
  // (min > max) when no pixel is valid.
  Eigen::Vector3d points_min_world_m = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d points_max_world_m = Eigen::Vector3d::Constant(-1.0);
};

// Validates and preprocesses a frame: counts to metres, invalid pixels,
// discontinuities and the world bounding box. INVALID_ARGUMENT naming the
// field for an inconsistent frame.
absl::StatusOr<PreprocessedFrame> PreprocessFrame(RangeFrame frame,
                                                  const PreprocessOptions& options = {});

}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSED_FRAME_H_
