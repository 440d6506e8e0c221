#ifndef LOCUS_SENSOR_BRIDGE_SIM_PLANE_WAVES_H_
#define LOCUS_SENSOR_BRIDGE_SIM_PLANE_WAVES_H_

#include <cstdint>
#include <vector>

#include "Eigen/Core"

namespace locus::sim {

// One sinusoidal undulation of the ground (world frame):
//   z(x, y) = amplitude_m * sin(2 pi / wavelength_m * (cos(dir) x + sin(dir) y) + phase_rad)
struct PlaneWave {
  double amplitude_m = 0.0;
  double wavelength_m = 1.0;
  double direction_rad = 0.0;  // direction of travel, from +x towards +y
  double phase_rad = 0.0;
};

// Sum of the waves at world (x, y), metres.
double EvaluateWaves(const std::vector<PlaneWave>& waves, double x_m, double y_m);

// Gradient (dz/dx, dz/dy) of the sum at world (x, y).
Eigen::Vector2d EvaluateWaveGradient(const std::vector<PlaneWave>& waves, double x_m, double y_m);

// Upper bound on the slope (|gradient|) of the sum: sum of 2 pi A / lambda.
double MaxWaveSlope(const std::vector<PlaneWave>& waves);

// The sum sampled on a grid laid out as HeightField's (sample (r, c) at
// origin + (c res, r res), row-major), computed separably.
std::vector<float> SampleWaves(const std::vector<PlaneWave>& waves, const Eigen::Vector2d& origin_m,
                               double resolution_m, int rows, int cols);

// `count` waves with wavelengths uniform in [min, max] metres, uniform
// directions and phases, each of amplitude `amplitude_m`; a function of the
// arguments only (the same seed gives the same waves everywhere).
std::vector<PlaneWave> RandomWaves(uint64_t seed, int count, double min_wavelength_m,
                                   double max_wavelength_m, double amplitude_m);

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_PLANE_WAVES_H_
