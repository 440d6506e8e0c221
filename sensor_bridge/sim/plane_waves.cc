#include "sensor_bridge/sim/plane_waves.h"

#include <cmath>
#include <cstddef>
#include <numbers>

#include "sensor_bridge/sim/internal/random.h"

namespace locus::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Eigen::Vector2d WaveVector(const PlaneWave& wave) {
  const double k = kTwoPi / wave.wavelength_m;
  return Eigen::Vector2d(k * std::cos(wave.direction_rad), k * std::sin(wave.direction_rad));
}

// Adds one wave to the grid: sin(kx x + (ky y + phase)) expanded so that the
// trigonometry runs once per row and once per column.
void AddWave(const PlaneWave& wave, const Eigen::Vector2d& origin_m, double resolution_m, int rows,
             int cols, std::vector<float>& heights) {
  const Eigen::Vector2d k = WaveVector(wave);
  std::vector<double> sin_x(cols), cos_x(cols);
  for (int c = 0; c < cols; ++c) {
    const double a = k.x() * (origin_m.x() + c * resolution_m);
    sin_x[c] = wave.amplitude_m * std::sin(a);
    cos_x[c] = wave.amplitude_m * std::cos(a);
  }
  for (int r = 0; r < rows; ++r) {
    const double b = k.y() * (origin_m.y() + r * resolution_m) + wave.phase_rad;
    const double sin_y = std::sin(b);
    const double cos_y = std::cos(b);
    float* row = &heights[static_cast<std::size_t>(r) * cols];
    for (int c = 0; c < cols; ++c) {
      row[c] += static_cast<float>(sin_x[c] * cos_y + cos_x[c] * sin_y);
    }
  }
}

}  // namespace

double EvaluateWaves(const std::vector<PlaneWave>& waves, double x_m, double y_m) {
  double z = 0.0;
  for (const PlaneWave& wave : waves) {
    const Eigen::Vector2d k = WaveVector(wave);
    z += wave.amplitude_m * std::sin(k.x() * x_m + k.y() * y_m + wave.phase_rad);
  }
  return z;
}

Eigen::Vector2d EvaluateWaveGradient(const std::vector<PlaneWave>& waves, double x_m, double y_m) {
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  for (const PlaneWave& wave : waves) {
    const Eigen::Vector2d k = WaveVector(wave);
    gradient += wave.amplitude_m * std::cos(k.x() * x_m + k.y() * y_m + wave.phase_rad) * k;
  }
  return gradient;
}

double MaxWaveSlope(const std::vector<PlaneWave>& waves) {
  double slope = 0.0;
  for (const PlaneWave& wave : waves) {
    slope += kTwoPi * std::abs(wave.amplitude_m) / wave.wavelength_m;
  }
  return slope;
}

std::vector<float> SampleWaves(const std::vector<PlaneWave>& waves, const Eigen::Vector2d& origin_m,
                               double resolution_m, int rows, int cols) {
  std::vector<float> heights(static_cast<std::size_t>(rows) * cols, 0.0f);
  for (const PlaneWave& wave : waves) {
    AddWave(wave, origin_m, resolution_m, rows, cols, heights);
  }
  return heights;
}

std::vector<PlaneWave> RandomWaves(uint64_t seed, int count, double min_wavelength_m,
                                   double max_wavelength_m, double amplitude_m) {
  internal::Random random(seed);
  std::vector<PlaneWave> waves;
  waves.reserve(count);
  for (int i = 0; i < count; ++i) {
    PlaneWave wave;
    wave.amplitude_m = amplitude_m;
    wave.wavelength_m = random.Uniform(min_wavelength_m, max_wavelength_m);
    wave.direction_rad = random.Uniform(0.0, kTwoPi);
    wave.phase_rad = random.Uniform(0.0, kTwoPi);
    waves.push_back(wave);
  }
  return waves;
}

}  // namespace locus::sim
