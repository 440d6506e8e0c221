#include "tests/client/planner/foothold_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "Eigen/Cholesky"

namespace locus::planner::testing {
namespace {

constexpr double kSampleStepM = 0.01;
// A boulder point whose surface is within this of the terrain's makes the
// terrain there (the height field is float, sampled on a grid).
constexpr double kOnSurfaceToleranceM = 0.01;

bool OnBoulder(const sim::ObstacleCourseLayout& layout, const sim::Boulder& boulder,
               const sim::HeightField& terrain, const Eigen::Vector2d& p) {
  const std::optional<double> above = boulder.HeightAboveBase(p.x(), p.y());
  if (!above || *above <= 0.0) return false;
  const double base = layout.SandHeightAt(boulder.center_m.x(), boulder.center_m.y());
  return base + *above >= terrain.HeightAt(p.x(), p.y()) - kOnSurfaceToleranceM;
}

}  // namespace

FootTruth MeasureFootTruth(const sim::ObstacleCourseLayout& layout, const sim::HeightField& terrain,
                           const Eigen::Vector2d& centre_m, double radius_m) {
  FootTruth truth;
  truth.height_m = terrain.HeightAt(centre_m.x(), centre_m.y());
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -lowest;
  bool in_ditch = false, beside_ditch = false;
  std::vector<int> boulder_points(layout.boulders.size(), 0);
  int points = 0;
  const int n = static_cast<int>(std::floor(radius_m / kSampleStepM));
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      const Eigen::Vector2d d(i * kSampleStepM, j * kSampleStepM);
      if (d.norm() > radius_m) continue;
      const Eigen::Vector2d p = centre_m + d;
      const double z = terrain.HeightAt(p.x(), p.y());
      const Eigen::Vector3d a(1.0, d.x(), d.y());
      normal += a * a.transpose();
      rhs += a * z;
      lowest = std::min(lowest, z);
      highest = std::max(highest, z);
      const double depth = layout.ditch.DepthAt(p.x(), p.y());
      (depth > 0.0 ? in_ditch : beside_ditch) = true;
      if (depth > 0.0 && depth < layout.ditch.depth_m) truth.on_ditch_wall = true;
      for (std::size_t b = 0; b < layout.boulders.size(); ++b) {
        boulder_points[b] += OnBoulder(layout, layout.boulders[b], terrain, p);
      }
      ++points;
    }
  }
  const Eigen::Vector3d plane = normal.ldlt().solve(rhs);
  truth.slope_rad = std::atan(std::hypot(plane[1], plane[2]));
  truth.height_range_m = highest - lowest;
  truth.on_ditch_wall = truth.on_ditch_wall || (in_ditch && beside_ditch);
  for (const int on : boulder_points) {
    if (on > 0 && on < points) truth.on_boulder_edge = true;
  }
  return truth;
}

}  // namespace locus::planner::testing
