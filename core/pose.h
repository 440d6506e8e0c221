#ifndef LOCUS_CORE_POSE_H_
#define LOCUS_CORE_POSE_H_

#include "Eigen/Geometry"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace locus::core {

// A rigid transform `a_in_b` takes points from frame a to frame b:
// p_b = a_in_b * p_a. Metres and radians; frames are right-handed.
using Pose3 = Eigen::Isometry3d;

// Builds a pose from a translation (metres) and roll/pitch/yaw (radians),
// applied as R = Rz(yaw) * Ry(pitch) * Rx(roll).
Pose3 PoseFromTranslationRpy(const Eigen::Vector3d& translation_m, double roll_rad,
                             double pitch_rad, double yaw_rad);

// Builds a pose from a translation and a unit quaternion (w, x, y, z).
Pose3 PoseFromTranslationQuaternion(const Eigen::Vector3d& translation_m,
                                    const Eigen::Quaterniond& rotation);

// No position Locus handles (a pose's translation, a polygon's vertex, a
// band's limit) lies farther than this from its frame's origin along any
// axis: 1000 km, beyond any site a robot maps, and far inside the range
// where a double still resolves a micrometre.
inline constexpr double kMaxCoordinateM = 1e6;

// OK when every element is finite, each translation component within
// +-kMaxCoordinateM and the rotation orthonormal with determinant +1 (within
// 1e-6). INVALID_ARGUMENT naming `field` (".translation_m" or ".rotation"
// appended; core::FieldError) otherwise.
absl::Status ValidatePose(const Pose3& pose, absl::string_view field);

// True when the two poses differ by at most `translation_tol_m` in position
// and `rotation_tol_rad` in orientation.
bool PosesAgree(const Pose3& a, const Pose3& b, double translation_tol_m, double rotation_tol_rad);

}  // namespace locus::core

#endif  // LOCUS_CORE_POSE_H_
