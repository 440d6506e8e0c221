#ifndef LOCUS_SENSOR_BRIDGE_SIM_WALK_H_
#define LOCUS_SENSOR_BRIDGE_SIM_WALK_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "core/pose.h"
#include "core/range_frame.h"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/terrains.h"

namespace locus::sim {

// 2024-01-01T00:00:00Z: the acquisition time of a walk's first frame.
inline constexpr int64_t kDefaultWalkEpochNs = 1'704'067'200'000'000'000;

// Nominal foot positions (x, y) in the body frame, metres: front, middle and
// rear pairs, left (+y) then right. Leg i of the RobotState is entry i.
inline constexpr int kHexapodLegCount = 6;
inline constexpr std::array<std::array<double, 2>, kHexapodLegCount> kHexapodFeetXyBodyM = {{
    {{1.2, 1.0}},
    {{1.2, -1.0}},
    {{0.0, 1.0}},
    {{0.0, -1.0}},
    {{-1.2, 1.0}},
    {{-1.2, -1.0}},
}};

struct WalkOptions {
  double step_length_m = 0.5;                            // body travel per step
  double body_height_m = 2.0;                            // body origin above the terrain under it
  double turn_per_step_rad = 0.0;                        // yaw change per step (positive: left)
  Eigen::Vector2d start_xy_m = Eigen::Vector2d::Zero();  // world
  double start_yaw_rad = 0.0;                            // heading, from +x towards +y
  int64_t start_time_ns = kDefaultWalkEpochNs;           // acquired_ns of frame 1
  int64_t step_period_ns = 2'000'000'000;                // between frames

  // OK when the lengths and angles are finite, the step length >= 0, the
  // body height > 0 and the period > 0; INVALID_ARGUMENT naming the field.
  absl::Status Validate() const;
};

// A hexapod walking over a height field in discrete steps, acquiring one
// frame after each move (the paper's Perception Imaging Manager cycle).
//
// The body is level (roll = pitch = 0) at (x, y, terrain height under the
// body origin + body_height_m) with yaw along the path; each step moves the
// body step_length_m along the chord of an arc turning turn_per_step_rad.
// Every foot stands on the terrain at its nominal (x, y) in the body frame:
// foot z (body frame) = terrain height at the foot - body z; all in contact.
// Walking off the terrain is allowed: heights clamp to its border and rays
// beyond it return nothing.
class SimulatedWalk {
 public:
  // Non-owning: `terrain` must outlive the walk. `walk` and `scanner` must
  // be valid (aborts otherwise; see their Validate()).
  SimulatedWalk(const HeightField& terrain, WalkOptions walk, ScannerSimOptions scanner,
                uint64_t seed, std::string source_id = "sim");
  // A temporary terrain would dangle: pass a shared_ptr instead.
  SimulatedWalk(HeightField&& terrain, WalkOptions walk, ScannerSimOptions scanner, uint64_t seed,
                std::string source_id = "sim") = delete;
  // Shares ownership of the terrain.
  SimulatedWalk(std::shared_ptr<const HeightField> terrain, WalkOptions walk,
                ScannerSimOptions scanner, uint64_t seed, std::string source_id = "sim");

  // The next frame: the first at the start pose, then each after one step.
  // frame_id counts from 1; acquired_ns = start_time_ns + (frame_id - 1) *
  // step_period_ns; sensor_in_body = DefaultSensorInBody().
  core::RangeFrame NextFrame();
  // As NextFrame, with the artefact masks and true ranges
  // (ScannerSimulator::AcquireWithTruth).
  FrameWithTruth NextFrameWithTruth();
  // Moves on `frames` frames without acquiring them (no ray casting): the
  // next NextFrame() is the one that would have followed them, the same
  // frame (ids, times, poses and noise are functions of the frame id).
  void Skip(uint64_t frames);

  // The scanner's options from the next frame on (a sensor whose range
  // drifts with its temperature); must be valid (aborts otherwise).
  void SetScannerOptions(const ScannerSimOptions& options);

  // The robot state of the latest frame (the start state before the first).
  const core::RobotState& robot() const { return robot_; }
  // Frames acquired so far.
  uint64_t frames_acquired() const { return frames_acquired_; }
  const HeightField& terrain() const { return *terrain_; }
  const ScannerSimulator& scanner() const { return scanner_; }
  const WalkOptions& options() const { return options_; }
  const core::Pose3& sensor_in_body() const { return sensor_in_body_; }

 private:
  void Step();
  void UpdateRobotState();

  std::shared_ptr<const HeightField> terrain_;
  WalkOptions options_;
  ScannerSimulator scanner_;
  uint64_t scanner_seed_;
  std::string source_id_;
  core::Pose3 sensor_in_body_;
  Eigen::Vector2d xy_m_;
  double yaw_rad_;
  uint64_t frames_acquired_ = 0;
  core::RobotState robot_;
};

// A walk over MakeScenarioTerrain(scenario, seed), which it owns, from the
// world origin heading +x with the default options and range noise of
// `noise_sigma_m` (metres, >= 0). The noise seed is derived from `seed`.
SimulatedWalk MakeScenarioWalk(Scenario scenario, double noise_sigma_m, uint64_t seed,
                               std::string source_id = "sim");

// The same walk (default options, the noise seed derived from `seed`) over
// any terrain, with the scanner's options as given.
SimulatedWalk MakeScenarioWalk(std::shared_ptr<const HeightField> terrain,
                               ScannerSimOptions scanner, uint64_t seed, std::string source_id);

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_WALK_H_
