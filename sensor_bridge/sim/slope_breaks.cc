#include "sensor_bridge/sim/slope_breaks.h"

#include <cmath>
#include <numbers>

#include "sensor_bridge/sim/internal/random.h"

namespace locus::sim {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
const Eigen::Vector2d kMinM(-5.0, -15.0);
const Eigen::Vector2d kMaxM(45.0, 15.0);
constexpr double kResolutionM = 0.05;
constexpr uint64_t kCreaseStream = 21;

HeightField Sample(const std::function<double(double, double)>& height) {
  const int rows = static_cast<int>(std::ceil((kMaxM.y() - kMinM.y()) / kResolutionM)) + 1;
  const int cols = static_cast<int>(std::ceil((kMaxM.x() - kMinM.x()) / kResolutionM)) + 1;
  return HeightField::FromFunction(kMinM, kResolutionM, rows, cols, height);
}

// A triangle wave of unit period: 0 at integers, 0.5 at half-integers,
// slope +-1 between.
double Triangle(double t) { return std::abs(t - std::floor(t + 0.5)); }

}  // namespace

HeightField MakeCreaseField(uint64_t seed) {
  internal::Random random(internal::DeriveSeed(seed, kCreaseStream));
  struct Wave {
    Eigen::Vector2d direction;
    double wavelength_m, amplitude_m, phase;
  };
  Wave waves[2];
  for (Wave& wave : waves) {
    const double angle = random.Uniform(20.0, 70.0) * kDegree * (random.Uniform() < 0.5 ? -1 : 1);
    wave.direction = Eigen::Vector2d(std::cos(angle), std::sin(angle));
    wave.wavelength_m = random.Uniform(3.0, 6.0);
    // A triangle wave of period L and peak-to-peak A has flanks of 2 A / L.
    wave.amplitude_m = 0.5 * wave.wavelength_m * std::tan(random.Uniform(22.0, 32.0) * kDegree);
    wave.phase = random.Uniform();
  }
  return Sample([waves](double x, double y) {
    double z = 0.0;
    for (const Wave& wave : waves) {
      const double t = wave.direction.dot(Eigen::Vector2d(x, y)) / wave.wavelength_m + wave.phase;
      z += 2.0 * wave.amplitude_m * (Triangle(t) - 0.25);
    }
    return z;
  });
}

HeightField MakeTerracedSlope() {
  constexpr double kStartM = 3.0;
  constexpr double kTreadM = 1.2;
  constexpr double kRiserHeightM = 0.3;
  const double tread_rise_m = kTreadM * std::tan(3.0 * kDegree);
  const double riser_run_m = kRiserHeightM / std::tan(60.0 * kDegree);
  const double period_m = kTreadM + riser_run_m;
  return Sample([=](double x, double) {
    if (x <= kStartM) return 0.0;
    const double s = x - kStartM;
    const double steps = std::floor(s / period_m);
    const double within = s - steps * period_m;
    const double base = steps * (tread_rise_m + kRiserHeightM);
    return within < kTreadM
               ? base + within / kTreadM * tread_rise_m
               : base + tread_rise_m + (within - kTreadM) / riser_run_m * kRiserHeightM;
  });
}

}  // namespace locus::sim
