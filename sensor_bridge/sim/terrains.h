#ifndef LOCUS_SENSOR_BRIDGE_SIM_TERRAINS_H_
#define LOCUS_SENSOR_BRIDGE_SIM_TERRAINS_H_

#include <cstdint>
#include <string_view>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "sensor_bridge/sim/height_field.h"

namespace locus::sim {

// Terrains with known truth (world frame, z up, metres). The grids span
// [min_m, max_m] with samples at min_m + multiples of resolution_m (the last
// row and column reach max_m or just beyond it). Random terrains are
// functions of their seed alone (std::mt19937_64, never the clock).
// Arguments must describe a grid of at least 2 x 2 samples with a finite
// resolution > 0 (a programming error otherwise: aborts).

// A level plane z = height_m.
HeightField MakePlane(double height_m, Eigen::Vector2d min_m, Eigen::Vector2d max_m,
                      double resolution_m);

// A tilted plane through z = 0 at the world origin, descending at
// `slope_rad` towards the world-frame azimuth `downhill_azimuth_rad` (from +x
// towards +y): z = -tan(slope) * (cos(az) x + sin(az) y).
HeightField MakeSlope(double slope_rad, double downhill_azimuth_rad, Eigen::Vector2d min_m,
                      Eigen::Vector2d max_m, double resolution_m);

// The paper's indoor obstacle course, x in [-5, 45], y in [-15, 15] at a
// 2 cm grid: rolling sand, boulders 0.5-1.5 m tall, a 0.5 m deep ditch and a
// 30 degree ramp placed along the default walk. See obstacle_course.h for
// the layout (RenderObstacleCourse(MakeObstacleCourseLayout(seed))).
HeightField MakeObstacleCourse(uint64_t seed);

// The paper's rolling outdoor field, x in [-5, 45], y in [-15, 15] at a
// 5 cm grid: smooth hills of 15-30 m wavelength, peaks about 1-2 m from the
// mean, slopes up to 15 degrees, plus faint 2-4 m undulations.
HeightField MakeRollingField(uint64_t seed);

enum class Scenario { kObstacleCourse, kField };

// "obstacle-course" or "field"; INVALID_ARGUMENT naming --scenario otherwise.
absl::StatusOr<Scenario> ParseScenario(std::string_view name);

// The flag spelling of a scenario (the inverse of ParseScenario).
std::string_view ScenarioName(Scenario scenario);

// MakeObstacleCourse(seed) or MakeRollingField(seed).
HeightField MakeScenarioTerrain(Scenario scenario, uint64_t seed);

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_TERRAINS_H_
