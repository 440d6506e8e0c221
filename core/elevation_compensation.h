#ifndef LOCUS_CORE_ELEVATION_COMPENSATION_H_
#define LOCUS_CORE_ELEVATION_COMPENSATION_H_

// Closed-loop elevation error compensation (paper, section 6). After each
// step the feet in ground contact are the truth: the error of a step is
//   e_i = mean over its feet of (z_leg - z_map)
// (positive: the feet stand above the mapped terrain, the map is too low),
// and a PI controller turns the errors into a vertical correction
//   delta_z_i = k_p * e_i + k_i * sum_{j <= i} e_j
// (over the closed-loop steps) that is added to t_z of sensor_in_body of
// every frame when a map is built (core/elevation_correction.h). The
// measured errors already carry the correction in force, so the loop is a
// PI controller around a one-step delay: with 2 k_p + k_i < 2, k_p < 1 and
// k_i > 0 it is stable and drives the mean error to zero.

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/elevation_map.h"

namespace locus::core {

struct CompensationGains {
  double proportional = 0.1;  // the paper's k
  // Removes the steady-state error a drifting range leaves under k alone. A
  // drift ramping r per step is tracked r / integral behind: the paper's
  // temperature swing (up to 2.6 mm a step) is followed within about 1.3 cm.
  double integral = 0.2;
};

// Gains a request may set: each in [0, kMaxCompensationGain].
inline constexpr double kMaxCompensationGain = 1.0;
// |delta_z| never exceeds this (metres): a larger correction is a broken
// calibration, not drift. While clamped the integral stops growing.
inline constexpr double kMaxElevationCorrectionM = 0.5;
// The foot's disc over which the map's elevation is averaged (metres).
inline constexpr double kFootDiameterM = 0.30;
// Steps of history a controller keeps (the oldest go first).
inline constexpr std::size_t kMaxCompensationHistory = 100'000;
// Compensation::mean_error_m averages the newest this many steps.
inline constexpr int kMeanErrorWindowSteps = 100;

// OK for finite gains in [0, kMaxCompensationGain] with
// 2 * proportional + integral < 2 (a stable loop); INVALID_ARGUMENT naming
// `<prefix>gain_proportional` or `<prefix>gain_integral` otherwise.
absl::Status ValidateCompensationGains(const CompensationGains& gains,
                                       absl::string_view field_prefix = "");

// One step as the controller saw it.
struct CompensationStep {
  uint64_t step = 0;
  double error_m = 0.0;    // the step's mean error; NaN when no foot had a map
  double delta_z_m = 0.0;  // the correction in force after the step
  bool closed_loop = false;
  uint32_t contacts = 0;  // feet with a finite error
};

// A source's controller: configuration, state and history.
struct CompensationState {
  bool closed_loop = false;
  CompensationGains gains;
  double integral_error_m = 0.0;         // sum of the closed-loop steps' errors
  double delta_z_m = 0.0;                // the controller's output (in force when closed loop)
  uint64_t steps = 0;                    // steps recorded since the last reset
  uint64_t last_step = 0;                // 0: none yet
  std::deque<CompensationStep> history;  // oldest first, at most kMaxCompensationHistory

  // What maps get now: delta_z_m in closed loop, 0 in open loop.
  double CorrectionInForceM() const { return closed_loop ? delta_z_m : 0.0; }
  // Mean error of the newest kMeanErrorWindowSteps steps with a finite one;
  // NaN when there is none.
  double RecentMeanErrorM() const;
};

// Records step `step` with the errors of its feet (NaN where a foot had no
// map) and, in closed loop with a finite step error, updates the integral
// and delta_z (clamped to +-kMaxElevationCorrectionM, the integral held
// while clamped). Returns the recorded step. `step` must be after
// state->last_step (CheckStepIsNew).
CompensationStep AdvanceCompensation(CompensationState* state, uint64_t step,
                                     const std::vector<double>& foot_errors_m);

// OK when `step` > 0 comes after state.last_step; FAILED_PRECONDITION
// naming `field` otherwise (a retried report must not count twice).
absl::Status CheckStepIsNew(const CompensationState& state, uint64_t step, absl::string_view field);

// Applies a configuration: `reset` first clears the history, integral,
// delta_z and counters; then the given fields (unset: kept).
void ConfigureCompensationState(CompensationState* state, std::optional<bool> closed_loop,
                                std::optional<CompensationGains> gains, bool reset);

// The map's elevation under a foot: the mean elevation of the KNOWN cells
// whose centres lie within the disc of `diameter_m` around `foot_xy_m`
// (in the map's frame, which must be level: WORLD); NaN when none is KNOWN.
double MeanElevationOverDisc(const ElevationMap& map, const Eigen::Vector2d& foot_xy_m,
                             double diameter_m = kFootDiameterM);

}  // namespace locus::core

#endif  // LOCUS_CORE_ELEVATION_COMPENSATION_H_
