#include "sensor_bridge/sim/obstacle_course.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <utility>

#include "sensor_bridge/sim/internal/random.h"

namespace locus::sim {
namespace {

constexpr uint64_t kSandStream = 1;
constexpr uint64_t kRippleStream = 2;
constexpr uint64_t kBoulderStream = 3;
constexpr int kSmallBoulderCount = 10;
constexpr double kFeatureGapM = 0.5;  // clear ground between features

Boulder MakeBoulder(double x, double y, double height, double length, double width, double yaw_deg,
                    double exponent) {
  Boulder b;
  b.center_m = Eigen::Vector2d(x, y);
  b.height_m = height;
  b.length_m = length;
  b.width_m = width;
  b.yaw_rad = yaw_deg * std::numbers::pi / 180.0;
  b.exponent = exponent;
  return b;
}

// The large features, at fixed places along the default walk.
void AddFixedFeatures(ObstacleCourseLayout& layout) {
  layout.boulders = {
      MakeBoulder(5.0, 2.4, 1.0, 2.5, 2.0, 20.0, 2.2),
      MakeBoulder(7.5, -1.9, 0.5, 1.2, 1.0, -30.0, 2.5),
      MakeBoulder(12.0, 2.7, 1.5, 4.0, 2.0, 5.0, 2.4),  // the largest: 1.5 x 4 x 2 m
      MakeBoulder(30.0, -2.5, 1.0, 3.0, 2.0, -15.0, 2.2),
      MakeBoulder(35.0, 2.6, 1.0, 2.2, 2.0, 60.0, 2.6),
  };
  layout.ditch.center_x_m = 17.0;
  layout.ditch.min_y_m = -4.0;
  layout.ditch.max_y_m = 4.0;
  layout.ramp.start_x_m = 22.0;
  layout.ramp.min_y_m = -4.5;
  layout.ramp.max_y_m = -1.6;
  layout.ramp.top_length_m = 2.0;
  layout.ramp.base_z_m =
      layout.SandHeightAt(layout.ramp.start_x_m, 0.5 * (layout.ramp.min_y_m + layout.ramp.max_y_m));
}

// True when a circle of `radius` about `p` keeps kFeatureGapM from every
// feature already placed and from the walk's corridor.
bool IsClear(const ObstacleCourseLayout& layout, const Eigen::Vector2d& p, double radius) {
  const double margin = radius + kFeatureGapM;
  if (std::abs(p.y()) < 1.2 + margin) return false;  // the feet walk at |y| = 1
  for (const Boulder& other : layout.boulders) {
    if ((other.center_m - p).norm() < margin + other.FootprintRadiusM()) return false;
  }
  const Ditch& d = layout.ditch;
  if (std::abs(p.x() - d.center_x_m) < 0.5 * d.width_m + margin && p.y() > d.min_y_m - margin &&
      p.y() < d.max_y_m + margin) {
    return false;
  }
  const Ramp& r = layout.ramp;
  return !(p.x() > r.start_x_m - margin && p.x() < r.end_x_m() + margin &&
           p.y() > r.min_y_m - margin && p.y() < r.max_y_m + margin);
}

// Ten or so boulders about 0.5 m tall scattered beside the walk.
void AddSmallBoulders(uint64_t seed, ObstacleCourseLayout& layout) {
  internal::Random random(internal::DeriveSeed(seed, kBoulderStream));
  int placed = 0;
  for (int attempt = 0; attempt < 10000 && placed < kSmallBoulderCount; ++attempt) {
    // One draw per statement: argument evaluation order is unspecified.
    const double x = random.Uniform(2.0, 42.0);
    const double side = random.Uniform() < 0.5 ? -1.0 : 1.0;
    const double y = side * random.Uniform(2.0, 8.0);
    const double height = random.Uniform(0.5, 0.6);
    const double length = random.Uniform(1.0, 1.6);
    const double width = random.Uniform(0.8, 1.0) * length;
    const double yaw_deg = random.Uniform(0.0, 180.0);
    const double exponent = random.Uniform(2.0, 3.0);
    const Boulder b = MakeBoulder(x, y, height, length, width, yaw_deg, exponent);
    if (!IsClear(layout, b.center_m, b.FootprintRadiusM())) continue;
    layout.boulders.push_back(b);
    ++placed;
  }
}

// Grid index range [lo, hi] of samples whose coordinate lies in [min, max].
std::pair<int, int> SampleRange(double min_m, double max_m, double origin_m, double resolution_m,
                                int n) {
  const int lo = std::max(0, static_cast<int>(std::ceil((min_m - origin_m) / resolution_m)));
  const int hi = std::min(n - 1, static_cast<int>(std::floor((max_m - origin_m) / resolution_m)));
  return {lo, hi};
}

struct Grid {
  Eigen::Vector2d origin_m;
  double resolution_m;
  int rows;
  int cols;
};

// Calls f(x, y, height&) for every sample within the axis-aligned box.
template <typename F>
void ForEachSampleIn(const Grid& g, Eigen::Vector2d min_m, Eigen::Vector2d max_m,
                     std::vector<float>& heights, F&& f) {
  const auto [c0, c1] = SampleRange(min_m.x(), max_m.x(), g.origin_m.x(), g.resolution_m, g.cols);
  const auto [r0, r1] = SampleRange(min_m.y(), max_m.y(), g.origin_m.y(), g.resolution_m, g.rows);
  for (int r = r0; r <= r1; ++r) {
    const double y = g.origin_m.y() + r * g.resolution_m;
    for (int c = c0; c <= c1; ++c) {
      f(g.origin_m.x() + c * g.resolution_m, y, heights[static_cast<std::size_t>(r) * g.cols + c]);
    }
  }
}

void StampBoulder(const ObstacleCourseLayout& layout, const Boulder& b, const Grid& g,
                  std::vector<float>& heights) {
  const double base = layout.SandHeightAt(b.center_m.x(), b.center_m.y());
  const Eigen::Vector2d reach = Eigen::Vector2d::Constant(b.FootprintRadiusM());
  ForEachSampleIn(g, b.center_m - reach, b.center_m + reach, heights,
                  [&](double x, double y, float& h) {
                    if (auto z = b.HeightAboveBase(x, y)) {
                      h = std::max(h, static_cast<float>(base + *z));
                    }
                  });
}

void StampDitch(const Ditch& d, const Grid& g, std::vector<float>& heights) {
  const double half = 0.5 * d.width_m;
  ForEachSampleIn(g, Eigen::Vector2d(d.center_x_m - half, d.min_y_m),
                  Eigen::Vector2d(d.center_x_m + half, d.max_y_m), heights,
                  [&](double x, double y, float& h) { h -= static_cast<float>(d.DepthAt(x, y)); });
}

void StampRamp(const Ramp& ramp, const Grid& g, std::vector<float>& heights) {
  ForEachSampleIn(g, Eigen::Vector2d(ramp.start_x_m, ramp.min_y_m),
                  Eigen::Vector2d(ramp.end_x_m(), ramp.max_y_m), heights,
                  [&](double x, double y, float& h) {
                    if (auto z = ramp.SurfaceAt(x, y)) h = std::max(h, static_cast<float>(*z));
                  });
}

}  // namespace

std::optional<double> Boulder::HeightAboveBase(double x_m, double y_m) const {
  const Eigen::Vector2d d = Eigen::Vector2d(x_m, y_m) - center_m;
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  const double u = std::abs(c * d.x() + s * d.y()) / (0.5 * length_m);
  const double v = std::abs(-s * d.x() + c * d.y()) / (0.5 * width_m);
  const double footprint = std::pow(u, exponent) + std::pow(v, exponent);
  if (footprint >= 1.0) return std::nullopt;
  return height_m * std::pow(1.0 - footprint, 1.0 / exponent);
}

double Boulder::FootprintRadiusM() const {
  // The superellipse lies within the rectangle of its semi-axes.
  return 0.5 * std::hypot(length_m, width_m);
}

double Ditch::DepthAt(double x_m, double y_m) const {
  const double from_side = 0.5 * width_m - std::abs(x_m - center_x_m);
  const double from_end = std::min(y_m - min_y_m, max_y_m - y_m);
  const double inset = std::min(from_side, from_end);
  if (inset <= 0.0) return 0.0;
  return depth_m * std::min(1.0, inset / wall_run_m);
}

double Ramp::top_start_x_m() const { return start_x_m + height_m / std::tan(slope_rad); }

std::optional<double> Ramp::SurfaceAt(double x_m, double y_m) const {
  if (x_m < start_x_m || x_m > end_x_m() || y_m < min_y_m || y_m > max_y_m) return std::nullopt;
  return base_z_m + std::min((x_m - start_x_m) * std::tan(slope_rad), height_m);
}

ObstacleCourseLayout MakeObstacleCourseLayout(uint64_t seed) {
  ObstacleCourseLayout layout;
  // Rolling sand: three long undulations (up to +-0.18 m together) and a
  // faint ripple.
  layout.sand_waves = RandomWaves(internal::DeriveSeed(seed, kSandStream), 3, 5.0, 12.0, 0.06);
  for (const PlaneWave& ripple :
       RandomWaves(internal::DeriveSeed(seed, kRippleStream), 1, 0.6, 1.0, 0.01)) {
    layout.sand_waves.push_back(ripple);
  }
  AddFixedFeatures(layout);
  AddSmallBoulders(seed, layout);
  return layout;
}

HeightField RenderObstacleCourse(const ObstacleCourseLayout& layout) {
  const double res = layout.resolution_m;
  const Grid g{layout.min_m, res,
               static_cast<int>(std::lround((layout.max_m.y() - layout.min_m.y()) / res)) + 1,
               static_cast<int>(std::lround((layout.max_m.x() - layout.min_m.x()) / res)) + 1};
  std::vector<float> heights = SampleWaves(layout.sand_waves, g.origin_m, res, g.rows, g.cols);
  StampDitch(layout.ditch, g, heights);
  StampRamp(layout.ramp, g, heights);
  for (const Boulder& b : layout.boulders) StampBoulder(layout, b, g, heights);
  return HeightField(g.origin_m, res, g.rows, g.cols, std::move(heights));
}

}  // namespace locus::sim
