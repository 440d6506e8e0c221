#include "core/pose.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/status_macros.h"

namespace locus::core {

Pose3 PoseFromTranslationRpy(const Eigen::Vector3d& translation_m, double roll_rad,
                             double pitch_rad, double yaw_rad) {
  Pose3 pose = Pose3::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = translation_m;
  return pose;
}

Pose3 PoseFromTranslationQuaternion(const Eigen::Vector3d& translation_m,
                                    const Eigen::Quaterniond& rotation) {
  Pose3 pose = Pose3::Identity();
  pose.linear() = rotation.toRotationMatrix();
  pose.translation() = translation_m;
  return pose;
}

absl::Status ValidatePose(const Pose3& pose, absl::string_view field) {
  const std::string translation_field = absl::StrCat(field, ".translation_m");
  for (int axis = 0; axis < 3; ++axis) {
    LOCUS_RETURN_IF_ERROR(CheckFieldInRange(pose.translation()[axis], -kMaxCoordinateM,
                                            kMaxCoordinateM, "m", translation_field));
  }
  const Eigen::Matrix3d r = pose.linear();
  if (!r.allFinite()) return FieldError(absl::StrCat(field, ".rotation"), "not finite");
  const double orthonormal_error = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (orthonormal_error > 1e-6 || r.determinant() < 0.0) {
    return FieldError(
        absl::StrCat(field, ".rotation"),
        absl::StrCat("not a proper rotation (|R^T R - I| = ", orthonormal_error, ")"));
  }
  return absl::OkStatus();
}

bool PosesAgree(const Pose3& a, const Pose3& b, double translation_tol_m, double rotation_tol_rad) {
  const Pose3 delta = a.inverse() * b;
  const double angle = Eigen::AngleAxisd(delta.linear()).angle();
  return delta.translation().norm() <= translation_tol_m && std::abs(angle) <= rotation_tol_rad;
}

}  // namespace locus::core
