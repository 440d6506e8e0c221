#include "sensor_bridge/sim/drift_walk.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "sensor_bridge/sim/internal/random.h"
#include "sensor_bridge/sim/plane_waves.h"

namespace locus::sim {
namespace {

constexpr GroundMaterial kMaterials[] = {
    {"wet grass", 0.25},
    {"dry grass", 0.60},
    {"soil", 0.40},
};
constexpr double kTerrainResolutionM = 0.20;
constexpr double kMinPatchM = 15.0;
constexpr double kMaxPatchM = 35.0;
constexpr uint64_t kPatchStream = 0x5011;
constexpr uint64_t kNoiseStream = 0x401;

double WalkLengthM(const DriftWalkOptions& options) {
  return options.steps * options.step_length_m;
}

// Two undulations along the walk and one across, scaled so their summed
// slope stays within max_slope_rad.
std::vector<PlaneWave> DriftWaves(const DriftWalkOptions& options) {
  std::vector<PlaneWave> waves = {
      {0.8, 24.0, 0.1, 0.0}, {0.25, 13.0, -0.3, 1.0}, {0.1, 9.0, 1.3, 2.0}};
  const double scale = std::tan(options.max_slope_rad) / MaxWaveSlope(waves);
  for (PlaneWave& wave : waves) wave.amplitude_m *= std::min(1.0, scale);
  return waves;
}

}  // namespace

HeightField MakeDriftTerrain(const DriftWalkOptions& options) {
  const Eigen::Vector2d origin(-5.0, -6.0);
  const int cols =
      static_cast<int>(std::ceil((WalkLengthM(options) + 20.0) / kTerrainResolutionM)) + 1;
  const int rows = static_cast<int>(std::ceil(12.0 / kTerrainResolutionM)) + 1;
  return HeightField(origin, kTerrainResolutionM, rows, cols,
                     SampleWaves(DriftWaves(options), origin, kTerrainResolutionM, rows, cols));
}

DriftWalk::DriftWalk(const DriftWalkOptions& options, std::string source_id) : options_(options) {
  internal::Random random(internal::DeriveSeed(options.seed, kPatchStream));
  int material = 0;
  for (double x = -5.0; x < WalkLengthM(options) + 20.0;
       x += random.Uniform(kMinPatchM, kMaxPatchM)) {
    patch_start_x_m_.push_back(x);
    patch_material_.push_back(material);
    material = (material + 1 + static_cast<int>(random.Uniform() * 2.0)) % 3;
  }
  WalkOptions walk;
  walk.step_length_m = options.step_length_m;
  walk_ = std::make_unique<SimulatedWalk>(
      std::make_shared<const HeightField>(MakeDriftTerrain(options)), walk, ScannerAt(1),
      internal::DeriveSeed(options.seed, kNoiseStream), std::move(source_id));
}

double DriftWalk::TemperatureF(int step) const {
  const double phase = 2.0 * std::numbers::pi * step / options_.steps;
  return options_.start_temperature_f +
         0.5 * options_.temperature_swing_f * (1.0 - std::cos(phase));
}

double DriftWalk::TemperatureDriftM(int step) const {
  return options_.drift_m_per_degree_f * (TemperatureF(step) - options_.start_temperature_f);
}

const GroundMaterial& DriftWalk::MaterialAt(double x_m, double /*y_m*/) const {
  const auto after = std::upper_bound(patch_start_x_m_.begin(), patch_start_x_m_.end(), x_m);
  const std::size_t patch =
      after == patch_start_x_m_.begin() ? 0 : (after - patch_start_x_m_.begin()) - 1;
  return kMaterials[patch_material_[patch]];
}

ScannerSimOptions DriftWalk::ScannerAt(int step) const {
  ScannerSimOptions scanner;
  scanner.scanner.rows = options_.image_side_px;
  scanner.scanner.cols = options_.image_side_px;
  scanner.range_noise_sigma_m = options_.range_noise_sigma_m;
  scanner.range_bias_m = TemperatureDriftM(step);
  scanner.sensor_temperature_c = (TemperatureF(step) - 32.0) * 5.0 / 9.0;
  scanner.albedo = [this](double x, double y) { return MaterialAt(x, y).albedo; };
  scanner.scene_errors.dark_bias_m = options_.dark_bias_m;
  scanner.scene_errors.incidence_noise = true;
  return scanner;
}

core::RangeFrame DriftWalk::NextFrame() {
  walk_->SetScannerOptions(ScannerAt(steps_taken() + 1));
  return walk_->NextFrame();
}

std::vector<Eigen::Vector3d> DriftWalk::FeetInContact() const {
  const core::RobotState& robot = walk_->robot();
  std::vector<Eigen::Vector3d> feet;
  for (const core::LegState& leg : robot.legs) {
    if (leg.in_contact) feet.push_back(robot.body_in_world * leg.foot_in_body_m);
  }
  return feet;
}

}  // namespace locus::sim
