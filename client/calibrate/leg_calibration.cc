#include "client/calibrate/leg_calibration.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "Eigen/Geometry"
#include "core/status_macros.h"

namespace locus::calibrate {
namespace {

// Uniform in [lo, hi) from the engine's bits (the same on every standard
// library, unlike std::uniform_real_distribution).
double Uniform(std::mt19937_64& engine, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

double Gaussian(std::mt19937_64& engine) {
  const double u = std::max(Uniform(engine, 0.0, 1.0), 1e-300);
  return std::sqrt(-2.0 * std::log(u)) *
         std::cos(2.0 * std::numbers::pi * Uniform(engine, 0.0, 1.0));
}

}  // namespace

std::vector<Eigen::Vector3d> CalibrationFootPositions(int count, uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(static_cast<std::size_t>(std::max(count, 0)));
  for (int i = 0; i < count; ++i) {
    positions.emplace_back(Uniform(engine, 1.3, 2.5), Uniform(engine, -0.9, 0.9),
                           Uniform(engine, -1.5, -0.7));
  }
  return positions;
}

absl::StatusOr<CalibrationRun> CalibrateWithLeg(const FootCommand& move_foot_and_scan,
                                                const CalibrationOptions& options) {
  std::mt19937_64 encoders(options.seed ^ 0x5EED0E4C0DE5ull);
  CalibrationRun run;
  std::vector<Eigen::Vector3d> in_sensor, in_body;
  const std::vector<Eigen::Vector3d> commanded =
      CalibrationFootPositions(options.positions, options.seed);
  for (std::size_t i = 0; i < commanded.size(); ++i) {
    ++run.commanded;
    absl::StatusOr<FootDetection> foot =
        DetectFoot(move_foot_and_scan(commanded[i], i + 1), options.detector);
    if (!foot.ok()) continue;
    ++run.detected;
    in_sensor.push_back(foot->marker_in_sensor_m);
    // Where the leg says its foot is: the command, as the encoders read it.
    in_body.push_back(commanded[i] + options.encoder_noise_m * Eigen::Vector3d(Gaussian(encoders),
                                                                               Gaussian(encoders),
                                                                               Gaussian(encoders)));
  }
  LOCUS_ASSIGN_OR_RETURN(run.fit, core::FitSensorInBody(in_sensor, in_body, options.fit));
  return run;
}

core::Pose3 PerturbedMount(const core::Pose3& nominal, double max_offset_m, double max_angle_rad,
                           uint64_t seed) {
  std::mt19937_64 engine(seed);
  core::Pose3 mount = nominal;
  mount.translation() += Eigen::Vector3d(Uniform(engine, -max_offset_m, max_offset_m),
                                         Uniform(engine, -max_offset_m, max_offset_m),
                                         Uniform(engine, -max_offset_m, max_offset_m));
  // Turned about the scanner's own axes.
  mount.linear() =
      nominal.linear() *
      (Eigen::AngleAxisd(Uniform(engine, -max_angle_rad, max_angle_rad), Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(Uniform(engine, -max_angle_rad, max_angle_rad), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(Uniform(engine, -max_angle_rad, max_angle_rad), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return mount;
}

}  // namespace locus::calibrate
