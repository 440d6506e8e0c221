#ifndef LOCUS_CORE_PREPROCESSED_FRAME_H_
#define LOCUS_CORE_PREPROCESSED_FRAME_H_

#include <cstdint>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/pose.h"
#include "core/preprocessing/ambiguity_interval.h"
#include "core/preprocessing/known_region_defects.h"
#include "core/preprocessing/leg_mask.h"
#include "core/preprocessing/low_reflectance.h"
#include "core/preprocessing/mixed_pixels.h"
#include "core/preprocessing/pixel_rejection.h"
#include "core/preprocessing/range_edges.h"
#include "core/range_frame.h"
#include "core/range_pyramid.h"
#include "opencv2/core.hpp"

namespace locus::core {

// The Image Queue Manager's aggressive preprocessing (paper section 4.2):
// every stage's parameters, with named defaults. See core/preprocessing/.
struct PreprocessOptions {
  // Pixels whose reflectance is below this are no return (0 always is).
  uint16_t min_reflectance = 1;
  // (1) exit-window coating table and bottom-corner mask.
  KnownRegionDefectOptions known_region_defects;
  // (2) dark materials.
  LowReflectanceOptions low_reflectance;
  // (4) ranges folded beyond the ambiguity interval.
  AmbiguityIntervalOptions ambiguity_interval;
  // (5) the robot's legs (off unless configured).
  LegMaskOptions legs;
  // (3) mixed pixels right of near-to-far steps.
  MixedPixelOptions mixed_pixels;
  // (6) Canny range discontinuities.
  RangeEdgeOptions range_edges;
  // Safety net behind the Canny edges: four neighbouring pixels whose ranges
  // spread by more than
  //   max(discontinuity_min_jump_m, discontinuity_relative_jump * range,
  //       discontinuity_noise_sigmas * range_stddev_m)
  // straddle a range discontinuity (an occluding edge), not a surface.
  double discontinuity_min_jump_m = 0.15;
  double discontinuity_relative_jump = 0.03;
  double discontinuity_noise_sigmas = 6.0;
};

// Pixels each stage rejected in one frame (a pixel counts for the first
// stage that rejected it), plus the Canny edge pixels.
struct PreprocessStats {
  int no_return = 0;
  int known_region_defects = 0;
  int low_reflectance = 0;
  int beyond_ambiguity = 0;
  int robot_legs = 0;
  int mixed_pixels = 0;
  // Not rejections: pixels on Canny edges, and valid quads refused by the
  // spread test although no Canny edge touches them.
  int edge_pixels = 0;
  int quads_rejected_by_spread = 0;

  int rejected_total() const {
    return no_return + known_region_defects + low_reflectance + beyond_ambiguity + robot_legs +
           mixed_pixels;
  }
};

// A frame ready for the Local Terrain Mapper: ranges in metres, the pixels
// that may be interpolated, and where the frame's valid points lie.
struct PreprocessedFrame {
  RangeFrame frame;
  Pose3 world_in_sensor = Pose3::Identity();
  // rows x cols, metres (coating-corrected); NaN where the pixel is invalid.
  cv::Mat1f range_m;
  // (rows-1) x (cols-1): 1 where the quad of pixels (r, c)..(r+1, c+1) is four
  // valid pixels, none on a Canny edge, whose spread passes the
  // discontinuity test, so bilinear interpolation there samples one surface;
  // 0 otherwise.
  cv::Mat1b quad_ok;
  // rows x cols: 255 on a range discontinuity: the Canny edges, plus the
  // pixels of quads the spread test refused.
  cv::Mat1b edges;
  // Block minima of the interpolable ranges, for skipping free space.
  RangePyramid range_pyramid;
  int valid_pixels = 0;
  // World-frame bounding box of the valid pixels' points (metres); empty
  // (min > max) when no pixel is valid.
  Eigen::Vector3d points_min_world_m = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d points_max_world_m = Eigen::Vector3d::Constant(-1.0);
  // rows x cols: the PixelRejection of each pixel (0 = valid).
  cv::Mat1b invalid_reason;
  PreprocessStats stats;
};

// Validates and preprocesses a frame: counts to metres, then the stages
// (1) known-region defects, (2) low reflectance, (4) beyond the ambiguity
// interval, (5) legs, (3) mixed pixels, each invalidating pixels, then
// (6) Canny edges, interpolable quads, the range pyramid and the world
// bounding box. INVALID_ARGUMENT naming the field for an inconsistent frame;
// FAILED_PRECONDITION when the coating table does not fit the image.
absl::StatusOr<PreprocessedFrame> PreprocessFrame(RangeFrame frame,
                                                  const PreprocessOptions& options = {});

}  // namespace locus::core

#endif  // LOCUS_CORE_PREPROCESSED_FRAME_H_
