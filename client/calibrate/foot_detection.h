#ifndef LOCUS_CLIENT_CALIBRATE_FOOT_DETECTION_H_
#define LOCUS_CLIENT_CALIBRATE_FOOT_DETECTION_H_

// Finds the foot in a frame for scanner-to-body calibration (paper,
// section 3): the foot carries a bright, compact, round marker (a sphere of
// known radius). It is found in the reflectance image alone (OpenCV:
// threshold, connected components, the largest blob filling its enclosing
// circle), and its centre placed in 3-D: along the circle's centre ray, at
// the blob's ranges each moved back by the sphere's depth at its pixel.

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/range_frame.h"
#include "opencv2/core.hpp"

namespace locus::calibrate {

struct FootDetectorOptions {
  double marker_radius_m = 0.12;
  // Reflectance counts at or above which a pixel may be the marker.
  uint16_t min_reflectance_counts = 4000;
  int min_pixels = 6;
  // Pixels over the area of the blob's enclosing circle: a round blob is
  // about 1 (a strip hidden by the leg leaves most of it), a streak much less.
  double min_compactness = 0.45;
  // Of the blob's ranges, this fraction at either end is left out of the
  // mean (noise and pixels mixed with the background).
  double range_trim_fraction = 0.1;
};

struct FootDetection {
  Eigen::Vector3d marker_in_sensor_m = Eigen::Vector3d::Zero();  // the marker's centre
  cv::Point2d pixel;  // the centre of the blob's enclosing circle (col, row)
  int blob_pixels = 0;
};

// NOT_FOUND when no blob passes (the foot is out of view or hidden);
// INVALID_ARGUMENT for a frame whose samples do not match its scanner.
absl::StatusOr<FootDetection> DetectFoot(const core::RangeFrame& frame,
                                         const FootDetectorOptions& options = {});

}  // namespace locus::calibrate

#endif  // LOCUS_CLIENT_CALIBRATE_FOOT_DETECTION_H_
