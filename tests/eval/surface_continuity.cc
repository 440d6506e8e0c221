#include "tests/eval/surface_continuity.h"

#include <cmath>
#include <optional>

namespace locus::eval {
namespace {

constexpr int kRaysPerSide = 4;
constexpr double kRayMarchSlackM = 0.01;

}  // namespace

bool QuadSeesOneSurface(const sim::HeightField& terrain, const core::ScannerModel& scanner,
                        const core::Pose3& sensor_in_world, int row, int col, double max_range_m) {
  if (row < 0 || col < 0 || row + 1 >= scanner.rows || col + 1 >= scanner.cols) return false;
  const Eigen::Vector3d origin = sensor_in_world.translation();
  double range_m[kRaysPerSide][kRaysPerSide];
  for (int i = 0; i < kRaysPerSide; ++i) {
    for (int j = 0; j < kRaysPerSide; ++j) {
      const double step = 1.0 / (kRaysPerSide - 1);
      const Eigen::Vector3d ray =
          sensor_in_world.linear() * scanner.RayThrough(row + i * step, col + j * step);
      const std::optional<double> hit = terrain.IntersectRay(origin, ray, max_range_m);
      if (!hit || *hit <= 0.0) return false;
      range_m[i][j] = *hit;
    }
  }
  const double angle_rad = scanner.PixelAngleRad() / (kRaysPerSide - 1);
  const double per_metre = angle_rad * std::tan(kMaxIncidenceRad);
  const auto continuous = [per_metre](double a, double b) {
    return std::abs(a - b) <= per_metre * std::min(a, b) + kRayMarchSlackM;
  };
  for (int i = 0; i < kRaysPerSide; ++i) {
    for (int j = 0; j < kRaysPerSide; ++j) {
      if (i + 1 < kRaysPerSide && !continuous(range_m[i][j], range_m[i + 1][j])) return false;
      if (j + 1 < kRaysPerSide && !continuous(range_m[i][j], range_m[i][j + 1])) return false;
    }
  }
  return true;
}

}  // namespace locus::eval
