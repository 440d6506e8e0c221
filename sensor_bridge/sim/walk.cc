#include "sensor_bridge/sim/walk.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sensor_bridge/sim/internal/check.h"
#include "sensor_bridge/sim/internal/random.h"

namespace locus::sim {
namespace {

constexpr uint64_t kScenarioNoiseStream = 100;

const HeightField& CheckedTerrain(const std::shared_ptr<const HeightField>& terrain) {
  internal::CheckOk(terrain != nullptr ? absl::OkStatus()
                                       : absl::InvalidArgumentError("terrain: must not be null"),
                    "SimulatedWalk");
  return *terrain;
}

absl::Status CheckFinite(double value, const char* field) {
  if (std::isfinite(value)) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(field, ": must be finite"));
}

}  // namespace

absl::Status WalkOptions::Validate() const {
  for (const auto& [value, field] :
       {std::pair{step_length_m, "step_length_m"}, std::pair{body_height_m, "body_height_m"},
        std::pair{turn_per_step_rad, "turn_per_step_rad"}, std::pair{start_xy_m.x(), "start_xy_m"},
        std::pair{start_xy_m.y(), "start_xy_m"}, std::pair{start_yaw_rad, "start_yaw_rad"}}) {
    if (absl::Status status = CheckFinite(value, field); !status.ok()) return status;
  }
  if (step_length_m < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("step_length_m: must be >= 0, got ", step_length_m));
  }
  if (body_height_m <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("body_height_m: must be > 0, got ", body_height_m));
  }
  if (step_period_ns <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("step_period_ns: must be > 0, got ", step_period_ns));
  }
  return absl::OkStatus();
}

SimulatedWalk::SimulatedWalk(const HeightField& terrain, WalkOptions walk,
                             ScannerSimOptions scanner, uint64_t seed, std::string source_id)
    // Aliasing constructor with no owner: a non-owning pointer.
    : SimulatedWalk(
          std::shared_ptr<const HeightField>(std::shared_ptr<const HeightField>(), &terrain),
          std::move(walk), std::move(scanner), seed, std::move(source_id)) {}

SimulatedWalk::SimulatedWalk(std::shared_ptr<const HeightField> terrain, WalkOptions walk,
                             ScannerSimOptions scanner, uint64_t seed, std::string source_id)
    : terrain_(std::move(terrain)),
      options_(std::move(walk)),
      scanner_(CheckedTerrain(terrain_), std::move(scanner), seed),
      scanner_seed_(seed),
      source_id_(std::move(source_id)),
      sensor_in_body_(DefaultSensorInBody()),
      xy_m_(options_.start_xy_m),
      yaw_rad_(options_.start_yaw_rad) {
  internal::CheckOk(options_.Validate(), "SimulatedWalk");
  UpdateRobotState();
}

void SimulatedWalk::Step() {
  const double heading = yaw_rad_ + 0.5 * options_.turn_per_step_rad;
  xy_m_ += options_.step_length_m * Eigen::Vector2d(std::cos(heading), std::sin(heading));
  yaw_rad_ += options_.turn_per_step_rad;
}

void SimulatedWalk::UpdateRobotState() {
  const HeightField& terrain = *terrain_;
  const double body_z = terrain.HeightAt(xy_m_.x(), xy_m_.y()) + options_.body_height_m;
  robot_.body_in_world = core::PoseFromTranslationRpy(Eigen::Vector3d(xy_m_.x(), xy_m_.y(), body_z),
                                                      0.0, 0.0, yaw_rad_);
  robot_.legs.resize(kHexapodLegCount);
  for (int i = 0; i < kHexapodLegCount; ++i) {
    const Eigen::Vector2d foot_xy_body(kHexapodFeetXyBodyM[i][0], kHexapodFeetXyBodyM[i][1]);
    const Eigen::Vector3d foot_world =
        robot_.body_in_world * Eigen::Vector3d(foot_xy_body.x(), foot_xy_body.y(), 0.0);
    const double ground_z = terrain.HeightAt(foot_world.x(), foot_world.y());
    robot_.legs[i].foot_in_body_m =
        Eigen::Vector3d(foot_xy_body.x(), foot_xy_body.y(), ground_z - body_z);
    robot_.legs[i].in_contact = true;
  }
}

void SimulatedWalk::SetScannerOptions(const ScannerSimOptions& options) {
  scanner_ = ScannerSimulator(*terrain_, options, scanner_seed_);
}

core::RangeFrame SimulatedWalk::NextFrame() { return NextFrameWithTruth().frame; }

void SimulatedWalk::Skip(uint64_t frames) {
  for (uint64_t i = 0; i < frames; ++i) {
    if (frames_acquired_ > 0) {
      Step();
      UpdateRobotState();
    }
    ++frames_acquired_;
  }
}

FrameWithTruth SimulatedWalk::NextFrameWithTruth() {
  if (frames_acquired_ > 0) {
    Step();
    UpdateRobotState();
  }
  ++frames_acquired_;
  const int64_t acquired_ns =
      options_.start_time_ns + static_cast<int64_t>(frames_acquired_ - 1) * options_.step_period_ns;
  return scanner_.AcquireWithTruth(robot_, sensor_in_body_, source_id_, frames_acquired_,
                                   acquired_ns);
}

SimulatedWalk MakeScenarioWalk(Scenario scenario, double noise_sigma_m, uint64_t seed,
                               std::string source_id) {
  ScannerSimOptions scanner;
  scanner.range_noise_sigma_m = noise_sigma_m;
  return MakeScenarioWalk(std::make_shared<const HeightField>(MakeScenarioTerrain(scenario, seed)),
                          std::move(scanner), seed, std::move(source_id));
}

SimulatedWalk MakeScenarioWalk(std::shared_ptr<const HeightField> terrain,
                               ScannerSimOptions scanner, uint64_t seed, std::string source_id) {
  return SimulatedWalk(std::move(terrain), WalkOptions{}, std::move(scanner),
                       internal::DeriveSeed(seed, kScenarioNoiseStream), std::move(source_id));
}

}  // namespace locus::sim
