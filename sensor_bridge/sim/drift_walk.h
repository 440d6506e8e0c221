#ifndef LOCUS_SENSOR_BRIDGE_SIM_DRIFT_WALK_H_
#define LOCUS_SENSOR_BRIDGE_SIM_DRIFT_WALK_H_

// The paper's Figure 8 experiment in the simulator (section 6): a long walk
// over rolling grassland and soil, slopes up to 15 degrees, while the
// scanner's temperature swings 30 degrees F. The three causes of
// time-varying elevation error are all on:
//  1. temperature: every range reads drift_m_per_degree_f per degree F
//     above the start temperature long (1 cm per degree F, the paper's);
//  2. terrain type: wet grass, dry grass and soil in patches along the
//     walk, each of its own albedo; a return of albedo a reads
//     (1 - a) * dark_bias_m long (SceneRangeErrors);
//  3. slope: the range noise grows at grazing incidence (SceneRangeErrors).
// The feet stand on the true ground: the compensation's truth.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "Eigen/Core"
#include "core/range_frame.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/walk.h"

namespace locus::sim {

struct DriftWalkOptions {
  int steps = 371;                    // the paper's Figure 8
  double step_length_m = 0.46;        // 172 m in 371 steps
  double range_noise_sigma_m = 0.10;  // the paper's 10-15 cm precision
  // Pixels per image side (the Perceptron has 256; fewer keep a run short).
  int image_side_px = 128;
  double drift_m_per_degree_f = 0.01;
  // Temperature over the walk: start + swing * (1 - cos(2 pi s / steps)) / 2,
  // up and back down.
  double start_temperature_f = 50.0;
  double temperature_swing_f = 30.0;
  double dark_bias_m = 0.10;
  double max_slope_rad = 0.2618;  // 15 degrees
  uint64_t seed = 1;
};

// A surface material of the walk's ground.
struct GroundMaterial {
  std::string_view name;
  double albedo;  // (0, 1]
};

class DriftWalk {
 public:
  explicit DriftWalk(const DriftWalkOptions& options, std::string source_id = "sim");
  // The scanner asks this object for the ground's albedo.
  DriftWalk(const DriftWalk&) = delete;
  DriftWalk& operator=(const DriftWalk&) = delete;

  // The frame after the next step (the first at the start pose), the
  // scanner at that step's temperature. Step s (from 1) is frame s.
  core::RangeFrame NextFrame();

  // World-frame positions of the feet in ground contact after the latest
  // step (the soles, on the true ground).
  std::vector<Eigen::Vector3d> FeetInContact() const;

  // Step s's temperature (degrees F) and the range drift it causes (metres).
  double TemperatureF(int step) const;
  double TemperatureDriftM(int step) const;
  // The material of the ground at world (x, y).
  const GroundMaterial& MaterialAt(double x_m, double y_m) const;

  int steps_taken() const { return static_cast<int>(walk_->frames_acquired()); }
  const SimulatedWalk& walk() const { return *walk_; }
  const DriftWalkOptions& options() const { return options_; }

 private:
  ScannerSimOptions ScannerAt(int step) const;

  DriftWalkOptions options_;
  // Patch boundaries along x (metres) and each patch's material index.
  std::vector<double> patch_start_x_m_;
  std::vector<int> patch_material_;
  std::unique_ptr<SimulatedWalk> walk_;
};

// The walk's ground: x from -5 m to the walk's end plus 15 m, y within
// +-6 m, 20 cm samples; rolling hills whose slope stays within
// max_slope_rad.
HeightField MakeDriftTerrain(const DriftWalkOptions& options);

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_DRIFT_WALK_H_
