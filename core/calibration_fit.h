#ifndef LOCUS_CORE_CALIBRATION_FIT_H_
#define LOCUS_CORE_CALIBRATION_FIT_H_

// Scanner-to-body calibration from the legs (paper, section 3): the rigid
// transform sensor_in_body that best maps the foot positions the scanner
// measured (sensor frame) onto the same feet as the leg encoders place them
// (body frame), in the least-squares sense (Umeyama / Horn's closed form),
// with gross detections rejected.

#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/pose.h"

namespace locus::core {

struct CalibrationFitOptions {
  // A pair whose residual exceeds this many robust sigmas (1.4826 x the
  // median residual) is an outlier; never below min_outlier_residual_m.
  double outlier_sigmas = 3.0;
  double min_outlier_residual_m = 0.02;
  // Refits after rejecting, at most this many times.
  int max_rounds = 5;
};

struct CalibrationFit {
  Pose3 sensor_in_body = Pose3::Identity();
  // Per pair: |sensor_in_body * p_sensor - p_body| (metres) and whether it
  // was kept.
  std::vector<double> residual_m;
  std::vector<bool> inlier;
  int inliers = 0;
  double rms_residual_m = 0.0;  // over the inliers: the fit's accuracy
};

// A source's scanner-to-body calibration as the server keeps it.
struct SensorCalibration {
  Pose3 sensor_in_body = Pose3::Identity();
  double accuracy_m = 0.0;  // RMS residual of the fit
  int64_t fitted_ns = 0;    // when it was fitted, ns since the Unix epoch
};

// Fits sensor_in_body to pairs (points_in_sensor[i], points_in_body[i]).
// INVALID_ARGUMENT naming `points` when the sizes differ, fewer than 4
// pairs are given or kept, or a point is not finite; when the kept points
// are (nearly) collinear, which leaves a rotation free.
absl::StatusOr<CalibrationFit> FitSensorInBody(const std::vector<Eigen::Vector3d>& points_in_sensor,
                                               const std::vector<Eigen::Vector3d>& points_in_body,
                                               const CalibrationFitOptions& options = {});

// The angle (radians) of the rotation between two poses, and the distance
// (metres) between their translations.
double RotationAngleBetween(const Pose3& a, const Pose3& b);
double TranslationDistance(const Pose3& a, const Pose3& b);

}  // namespace locus::core

#endif  // LOCUS_CORE_CALIBRATION_FIT_H_
