#include "core/preprocessing/leg_mask.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "core/preprocessing/pixel_rejection.h"

namespace locus::core {
namespace {

// Closest approach between the ray t * u (t >= 0, |u| = 1) and the segment
// a + s (b - a), s in [0, 1]: returns the distance and the ray parameter.
void RaySegmentDistance(const Eigen::Vector3d& u, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b, double* distance, double* t_ray) {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  const double ud = u.dot(d);
  const double ua = u.dot(a);
  const double da = d.dot(a);
  // Minimise |t u - a - s d|^2 over t >= 0, s in [0, 1].
  const double denom = dd - ud * ud;  // |u| = 1
  double s = denom > 1e-12 ? (ud * ua - da) / denom : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  double t = std::max(0.0, ua + s * ud);
  // Re-solve s for that t, then t for that s (one alternation is exact for
  // a convex problem with one active bound).
  if (dd > 1e-12) s = std::clamp((t * ud - da) / dd, 0.0, 1.0);
  t = std::max(0.0, ua + s * ud);
  *distance = (t * u - a - s * d).norm();
  *t_ray = t;
}

// Leg `index`'s capsule (hip, radius) under `options`; nullopt when its
// geometry is unknown.
std::optional<std::pair<Eigen::Vector3d, double>> LegCapsule(const LegMaskOptions& options,
                                                             const LegState& leg,
                                                             std::size_t index) {
  if (leg.has_geometry()) return std::make_pair(leg.hip_in_body_m, leg.radius_m);
  if (options.enabled && index < options.geometry.hip_in_body_m.size()) {
    return std::make_pair(options.geometry.hip_in_body_m[index], options.geometry.radius_m);
  }
  return std::nullopt;
}

}  // namespace

LegGeometry HexapodLegGeometry() {
  LegGeometry geometry;
  constexpr double kHipX[3] = {1.0, 0.0, -1.0};
  for (int i = 0; i < 6; ++i) {
    geometry.hip_in_body_m.emplace_back(kHipX[i / 2], (i % 2 == 0) ? 0.5 : -0.5, 0.0);
  }
  return geometry;
}

bool MasksAnyLeg(const LegMaskOptions& options, const RangeFrame& frame) {
  for (std::size_t i = 0; i < frame.robot.legs.size(); ++i) {
    if (LegCapsule(options, frame.robot.legs[i], i)) return true;
  }
  return false;
}

cv::Mat1b LegMask(const LegMaskOptions& options, const RangeFrame& frame) {
  const ScannerModel& scanner = frame.scanner;
  cv::Mat1b mask = cv::Mat1b::zeros(scanner.rows, scanner.cols);
  const Pose3 body_in_sensor = frame.sensor_in_body.inverse();
  const double pixel_rad = scanner.PixelAngleRad();
  for (std::size_t leg = 0; leg < frame.robot.legs.size(); ++leg) {
    const std::optional<std::pair<Eigen::Vector3d, double>> capsule =
        LegCapsule(options, frame.robot.legs[leg], leg);
    if (!capsule) continue;
    const double radius = capsule->second + options.margin_m;
    const Eigen::Vector3d a = body_in_sensor * capsule->first;
    const Eigen::Vector3d b = body_in_sensor * frame.robot.legs[leg].foot_in_body_m;
    // Image bounding box of the capsule: project samples along the axis that
    // lie in front of the sensor, each widened by its angular radius.
    double row_lo = 1e9, row_hi = -1e9, col_lo = 1e9, col_hi = -1e9;
    constexpr int kSamples = 32;
    bool whole_image = false;
    for (int k = 0; k <= kSamples; ++k) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / kSamples);
      const double dist = p.norm();
      if (dist <= radius + 1e-3) {
        whole_image = true;  // the sensor is inside the capsule
        break;
      }
      if (p.x() <= radius) {
        // Behind or beside the sensor: the projection is unbounded; bound
        // conservatively by the whole image.
        if (p.x() > -radius) whole_image = true;
        continue;
      }
      const std::optional<PixelProjection> px = scanner.Project(p);
      if (!px) continue;
      const double spread =
          std::asin(std::min(1.0, radius / dist)) / pixel_rad + options.margin_px + 2.0;
      // Stretched by the projection's distortion off the boresight.
      const double stretch = dist / std::max(1e-3, p.x());
      row_lo = std::min(row_lo, px->row - spread * stretch);
      row_hi = std::max(row_hi, px->row + spread * stretch);
      col_lo = std::min(col_lo, px->col - spread * stretch);
      col_hi = std::max(col_hi, px->col + spread * stretch);
    }
    int r0 = 0, r1 = scanner.rows - 1, c0 = 0, c1 = scanner.cols - 1;
    if (!whole_image) {
      if (row_hi < row_lo) continue;  // nothing in front of the sensor
      r0 = std::max(0, static_cast<int>(std::floor(row_lo)));
      r1 = std::min(scanner.rows - 1, static_cast<int>(std::ceil(row_hi)));
      c0 = std::max(0, static_cast<int>(std::floor(col_lo)));
      c1 = std::min(scanner.cols - 1, static_cast<int>(std::ceil(col_hi)));
    }
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        if (mask(r, c)) continue;
        double distance, t;
        RaySegmentDistance(scanner.RayForPixel(r, c), a, b, &distance, &t);
        if (t <= 0.0) continue;
        if (distance <= radius + options.margin_px * pixel_rad * t) mask(r, c) = 255;
      }
    }
  }
  return mask;
}

int RejectLegs(const LegMaskOptions& options, const RangeFrame& frame, cv::Mat1f* range_m,
               cv::Mat1b* invalid_reason) {
  if (!MasksAnyLeg(options, frame)) return 0;
  const cv::Mat1b mask = LegMask(options, frame);
  int rejected = 0;
  for (int r = 0; r < mask.rows; ++r) {
    const uint8_t* mask_row = mask[r];
    for (int c = 0; c < mask.cols; ++c) {
      if (mask_row[c]) {
        rejected += preprocessing_internal::Reject(r, c, PixelRejection::kRobotLeg, range_m,
                                                   invalid_reason);
      }
    }
  }
  return rejected;
}

}  // namespace locus::core
