#include "core/calibration_fit.h"

#include <algorithm>
#include <cmath>

#include "Eigen/Geometry"
#include "Eigen/SVD"
#include "absl/strings/str_cat.h"
#include "core/field_error.h"

namespace locus::core {
namespace {

constexpr int kMinPairs = 4;
// Smallest ratio of the second to the first principal spread of the kept
// points: below it they lie on a line, about which the rotation is free.
constexpr double kMinSpreadRatio = 1e-3;

Eigen::Matrix3Xd Columns(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<bool>& keep) {
  Eigen::Matrix3Xd out(3, std::count(keep.begin(), keep.end(), true));
  int column = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (keep[i]) out.col(column++) = points[i];
  }
  return out;
}

bool Collinear(const Eigen::Matrix3Xd& points) {
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  const Eigen::Vector3d spread = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
  return !(spread(1) > kMinSpreadRatio * spread(0));
}

}  // namespace

absl::StatusOr<CalibrationFit> FitSensorInBody(const std::vector<Eigen::Vector3d>& points_in_sensor,
                                               const std::vector<Eigen::Vector3d>& points_in_body,
                                               const CalibrationFitOptions& options) {
  const std::size_t n = points_in_sensor.size();
  if (n != points_in_body.size() || n < kMinPairs) {
    return FieldError("points",
                      absl::StrCat("need at least ", kMinPairs, " pairs of equal count, got ", n,
                                   " and ", points_in_body.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!points_in_sensor[i].allFinite() || !points_in_body[i].allFinite()) {
      return FieldError("points", absl::StrCat("pair ", i, " is not finite"));
    }
  }
  CalibrationFit fit;
  fit.inlier.assign(n, true);
  for (int round = 0; round < options.max_rounds; ++round) {
    const Eigen::Matrix3Xd sensor = Columns(points_in_sensor, fit.inlier);
    if (sensor.cols() < kMinPairs) {
      return FieldError(
          "points", absl::StrCat("only ", sensor.cols(), " pairs left after rejecting outliers"));
    }
    if (Collinear(sensor)) {
      return FieldError("points", "the feet lie on a line: the rotation about it is undetermined");
    }
    fit.sensor_in_body.matrix() =
        Eigen::umeyama(sensor, Columns(points_in_body, fit.inlier), /*with_scaling=*/false);
    fit.residual_m.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      fit.residual_m[i] = (fit.sensor_in_body * points_in_sensor[i] - points_in_body[i]).norm();
    }
    std::vector<double> kept;
    for (std::size_t i = 0; i < n; ++i) {
      if (fit.inlier[i]) kept.push_back(fit.residual_m[i]);
    }
    std::nth_element(kept.begin(), kept.begin() + kept.size() / 2, kept.end());
    const double sigma = 1.4826 * kept[kept.size() / 2];
    const double limit = std::max(options.outlier_sigmas * sigma, options.min_outlier_residual_m);
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const bool keep = fit.residual_m[i] <= limit;
      changed |= keep != fit.inlier[i];
      fit.inlier[i] = keep;
    }
    if (!changed) break;
  }
  double sum_sq = 0.0;
  fit.inliers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!fit.inlier[i]) continue;
    sum_sq += fit.residual_m[i] * fit.residual_m[i];
    ++fit.inliers;
  }
  if (fit.inliers < kMinPairs) {
    return FieldError("points",
                      absl::StrCat("only ", fit.inliers, " pairs left after rejecting outliers"));
  }
  fit.rms_residual_m = std::sqrt(sum_sq / fit.inliers);
  return fit;
}

double RotationAngleBetween(const Pose3& a, const Pose3& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

double TranslationDistance(const Pose3& a, const Pose3& b) {
  return (a.translation() - b.translation()).norm();
}

}  // namespace locus::core
