#include "sensor_bridge/sim/terrains.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "absl/strings/str_cat.h"
#include "sensor_bridge/sim/internal/random.h"
#include "sensor_bridge/sim/obstacle_course.h"
#include "sensor_bridge/sim/plane_waves.h"

namespace locus::sim {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
const Eigen::Vector2d kScenarioMinM(-5.0, -15.0);
const Eigen::Vector2d kScenarioMaxM(45.0, 15.0);
constexpr double kFieldResolutionM = 0.05;
constexpr double kFieldMaxHillSlopeRad = 14.0 * kDegree;  // ripples add at most ~1 degree
constexpr uint64_t kFieldHillStream = 11;
constexpr uint64_t kFieldWaveStream = 12;
constexpr uint64_t kFieldRippleStream = 13;

int SampleCount(double min_m, double max_m, double resolution_m) {
  return static_cast<int>(std::ceil((max_m - min_m) / resolution_m - 1e-9)) + 1;
}

HeightField SampleBox(Eigen::Vector2d min_m, Eigen::Vector2d max_m, double resolution_m,
                      const std::function<double(double, double)>& height) {
  return HeightField::FromFunction(min_m, resolution_m,
                                   SampleCount(min_m.y(), max_m.y(), resolution_m),
                                   SampleCount(min_m.x(), max_m.x(), resolution_m), height);
}

// The rolling field: a broad Gaussian hill plus long waves, scaled together
// so the steepest slope over the extent is kFieldMaxHillSlopeRad, plus faint
// ripples.
struct RollingFieldModel {
  Eigen::Vector2d hill_center_m;
  double hill_height_m = 0.0;
  double hill_sigma_m = 1.0;
  std::vector<PlaneWave> waves;
  std::vector<PlaneWave> ripples;
  double scale = 1.0;  // applied to the hill and the waves

  double Hills(double x, double y) const {
    const double r2 = (Eigen::Vector2d(x, y) - hill_center_m).squaredNorm();
    return hill_height_m * std::exp(-0.5 * r2 / (hill_sigma_m * hill_sigma_m)) +
           EvaluateWaves(waves, x, y);
  }
  Eigen::Vector2d HillsGradient(double x, double y) const {
    const Eigen::Vector2d d = Eigen::Vector2d(x, y) - hill_center_m;
    const double s2 = hill_sigma_m * hill_sigma_m;
    return -hill_height_m * std::exp(-0.5 * d.squaredNorm() / s2) / s2 * d +
           EvaluateWaveGradient(waves, x, y);
  }
  double Height(double x, double y) const {
    return scale * Hills(x, y) + EvaluateWaves(ripples, x, y);
  }
};

// Steepest slope (|gradient|) of the unscaled hills on a 0.25 m lattice.
double SteepestHillSlope(const RollingFieldModel& model) {
  double steepest = 0.0;
  for (double y = kScenarioMinM.y(); y <= kScenarioMaxM.y(); y += 0.25) {
    for (double x = kScenarioMinM.x(); x <= kScenarioMaxM.x(); x += 0.25) {
      steepest = std::max(steepest, model.HillsGradient(x, y).norm());
    }
  }
  return steepest;
}

RollingFieldModel MakeRollingFieldModel(uint64_t seed) {
  RollingFieldModel model;
  internal::Random hill(internal::DeriveSeed(seed, kFieldHillStream));
  const double hill_x = hill.Uniform(10.0, 30.0);
  const double hill_y = hill.Uniform(-8.0, 8.0);
  model.hill_center_m = Eigen::Vector2d(hill_x, hill_y);
  model.hill_height_m = hill.Uniform(1.5, 2.5);
  model.hill_sigma_m = hill.Uniform(6.0, 9.0);
  model.waves = RandomWaves(internal::DeriveSeed(seed, kFieldWaveStream), 3, 15.0, 30.0, 0.6);
  model.ripples = RandomWaves(internal::DeriveSeed(seed, kFieldRippleStream), 2, 2.0, 4.0, 0.005);
  model.scale = std::tan(kFieldMaxHillSlopeRad) / SteepestHillSlope(model);
  return model;
}

}  // namespace

HeightField MakePlane(double height_m, Eigen::Vector2d min_m, Eigen::Vector2d max_m,
                      double resolution_m) {
  return SampleBox(min_m, max_m, resolution_m, [height_m](double, double) { return height_m; });
}

HeightField MakeSlope(double slope_rad, double downhill_azimuth_rad, Eigen::Vector2d min_m,
                      Eigen::Vector2d max_m, double resolution_m) {
  const double grade = std::tan(slope_rad);
  const double cx = std::cos(downhill_azimuth_rad);
  const double sy = std::sin(downhill_azimuth_rad);
  return SampleBox(min_m, max_m, resolution_m,
                   [=](double x, double y) { return -grade * (cx * x + sy * y); });
}

HeightField MakeObstacleCourse(uint64_t seed) {
  return RenderObstacleCourse(MakeObstacleCourseLayout(seed));
}

HeightField MakeRollingField(uint64_t seed) {
  const RollingFieldModel model = MakeRollingFieldModel(seed);
  return SampleBox(kScenarioMinM, kScenarioMaxM, kFieldResolutionM,
                   [&model](double x, double y) { return model.Height(x, y); });
}

absl::StatusOr<Scenario> ParseScenario(std::string_view name) {
  if (name == "obstacle-course") return Scenario::kObstacleCourse;
  if (name == "field") return Scenario::kField;
  return absl::InvalidArgumentError(absl::StrCat("--scenario: unknown scenario \"",
                                                 std::string(name),
                                                 "\"; expected \"obstacle-course\" or \"field\""));
}

std::string_view ScenarioName(Scenario scenario) {
  switch (scenario) {
    case Scenario::kObstacleCourse:
      return "obstacle-course";
    case Scenario::kField:
      return "field";
  }
  return "unknown";
}

HeightField MakeScenarioTerrain(Scenario scenario, uint64_t seed) {
  switch (scenario) {
    case Scenario::kObstacleCourse:
      return MakeObstacleCourse(seed);
    case Scenario::kField:
      return MakeRollingField(seed);
  }
  return MakeObstacleCourse(seed);
}

}  // namespace locus::sim
