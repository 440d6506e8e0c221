#include "core/elevation_compensation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/status_macros.h"

namespace locus::core {

absl::Status ValidateCompensationGains(const CompensationGains& gains,
                                       absl::string_view field_prefix) {
  const std::string proportional = absl::StrCat(field_prefix, "gain_proportional");
  const std::string integral = absl::StrCat(field_prefix, "gain_integral");
  LOCUS_RETURN_IF_ERROR(
      CheckFieldInRange(gains.proportional, 0.0, kMaxCompensationGain, "", proportional));
  LOCUS_RETURN_IF_ERROR(CheckFieldInRange(gains.integral, 0.0, kMaxCompensationGain, "", integral));
  // The loop z^2 + (k_p + k_i - 1) z - k_p = 0 has its roots inside the unit
  // circle only while 2 k_p + k_i < 2 (Jury), given k_p < 1.
  if (2.0 * gains.proportional + gains.integral >= 2.0) {
    return FieldError(integral, absl::StrCat("with gain_proportional ", gains.proportional,
                                             " the loop is unstable: 2 * gain_proportional + "
                                             "gain_integral must be < 2, got ",
                                             2.0 * gains.proportional + gains.integral));
  }
  return absl::OkStatus();
}

double CompensationState::RecentMeanErrorM() const {
  double sum = 0.0;
  int count = 0;
  for (auto it = history.rbegin(); it != history.rend() && count < kMeanErrorWindowSteps; ++it) {
    if (!std::isfinite(it->error_m)) continue;
    sum += it->error_m;
    ++count;
  }
  return count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

absl::Status CheckStepIsNew(const CompensationState& state, uint64_t step,
                            absl::string_view field) {
  if (step == 0) return FieldError(field, "must be > 0");
  if (step > state.last_step) return absl::OkStatus();
  return absl::FailedPreconditionError(
      absl::StrCat(field, ": ", step, " is not after the last reported step ", state.last_step,
                   " (a step is counted once; after a reset steps start again)"));
}

CompensationStep AdvanceCompensation(CompensationState* state, uint64_t step,
                                     const std::vector<double>& foot_errors_m) {
  CompensationStep recorded;
  recorded.step = step;
  double sum = 0.0;
  for (double error : foot_errors_m) {
    if (!std::isfinite(error)) continue;
    sum += error;
    ++recorded.contacts;
  }
  recorded.error_m =
      recorded.contacts > 0 ? sum / recorded.contacts : std::numeric_limits<double>::quiet_NaN();
  recorded.closed_loop = state->closed_loop;
  if (state->closed_loop && recorded.contacts > 0) {
    const double integral = state->integral_error_m + recorded.error_m;
    const double raw =
        state->gains.proportional * recorded.error_m + state->gains.integral * integral;
    state->delta_z_m = std::clamp(raw, -kMaxElevationCorrectionM, kMaxElevationCorrectionM);
    // Anti-windup: an integral that only pushes further into the clamp is not kept.
    if (raw == state->delta_z_m || std::abs(integral) < std::abs(state->integral_error_m)) {
      state->integral_error_m = integral;
    }
  }
  recorded.delta_z_m = state->CorrectionInForceM();
  state->last_step = step;
  ++state->steps;
  state->history.push_back(recorded);
  while (state->history.size() > kMaxCompensationHistory) state->history.pop_front();
  return recorded;
}

void ConfigureCompensationState(CompensationState* state, std::optional<bool> closed_loop,
                                std::optional<CompensationGains> gains, bool reset) {
  if (reset) {
    state->integral_error_m = 0.0;
    state->delta_z_m = 0.0;
    state->steps = 0;
    state->last_step = 0;
    state->history.clear();
  }
  if (closed_loop.has_value()) state->closed_loop = *closed_loop;
  if (gains.has_value()) state->gains = *gains;
}

double MeanElevationOverDisc(const ElevationMap& map, const Eigen::Vector2d& foot_xy_m,
                             double diameter_m) {
  const GridGeometry& grid = map.grid;
  const double radius_sq = 0.25 * diameter_m * diameter_m;
  double sum = 0.0;
  int count = 0;
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      if ((grid.CellCenter(r, c) - foot_xy_m).squaredNorm() > radius_sq) continue;
      const std::size_t index = grid.Index(r, c);
      if (map.LabelAt(index) != CellLabel::kKnown) continue;
      sum += map.elevation_m[index];
      ++count;
    }
  }
  return count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace locus::core
