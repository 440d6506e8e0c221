#include "proto/compensation_conversions.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/pose.h"
#include "core/range_frame.h"
#include "core/status_macros.h"

namespace locus::proto {

absl::StatusOr<ParsedFootContacts> FootContactsFromProto(
    const v1::ReportFootContactsRequest& request) {
  ParsedFootContacts out;
  LOCUS_RETURN_IF_ERROR(core::ValidateSourceId(request.source_id(), "source_id"));
  out.source_id = request.source_id();
  if (request.contacts_size() == 0 || request.contacts_size() > kMaxFootContacts) {
    return core::FieldError("contacts", absl::StrCat("must hold 1 to ", kMaxFootContacts,
                                                     " feet, got ", request.contacts_size()));
  }
  for (int i = 0; i < request.contacts_size(); ++i) {
    const v1::Vector3& foot = request.contacts(i).foot_in_world_m();
    const std::string field = absl::StrCat("contacts[", i, "].foot_in_world_m.");
    for (const auto& [value, axis] : {std::pair{foot.x(), "x"}, {foot.y(), "y"}, {foot.z(), "z"}}) {
      LOCUS_RETURN_IF_ERROR(core::CheckFieldInRange(
          value, -core::kMaxCoordinateM, core::kMaxCoordinateM, "m", absl::StrCat(field, axis)));
    }
    out.feet_in_world_m.emplace_back(foot.x(), foot.y(), foot.z());
  }
  if (request.step() == 0) return core::FieldError("step", "must be > 0");
  out.step = request.step();
  return out;
}

absl::StatusOr<ParsedCompensationConfig> CompensationConfigFromProto(
    const v1::ConfigureCompensationRequest& request, const core::CompensationGains& current) {
  ParsedCompensationConfig out;
  LOCUS_RETURN_IF_ERROR(core::ValidateSourceId(request.source_id(), "source_id"));
  out.source_id = request.source_id();
  if (request.has_enabled()) out.closed_loop = request.enabled();
  if (request.has_gain_proportional() || request.has_gain_integral()) {
    core::CompensationGains gains = current;
    if (request.has_gain_proportional()) gains.proportional = request.gain_proportional();
    if (request.has_gain_integral()) gains.integral = request.gain_integral();
    LOCUS_RETURN_IF_ERROR(core::ValidateCompensationGains(gains));
    out.gains = gains;
  }
  out.reset = request.reset();
  return out;
}

void CompensationToProto(const std::string& source_id, const core::CompensationState& state,
                         uint32_t max_history, v1::Compensation* out) {
  out->set_source_id(source_id);
  out->set_enabled(state.closed_loop);
  out->set_gain_proportional(state.gains.proportional);
  out->set_gain_integral(state.gains.integral);
  out->set_delta_z_m(state.CorrectionInForceM());
  out->set_steps(static_cast<uint32_t>(std::min<uint64_t>(state.steps, UINT32_MAX)));
  out->set_mean_error_m(state.RecentMeanErrorM());
  out->set_last_step(state.last_step);
  out->set_integral_error_m(state.integral_error_m);
  const std::size_t kept = state.history.size();
  const std::size_t first = max_history == 0 || max_history >= kept ? 0 : kept - max_history;
  for (std::size_t i = first; i < kept; ++i) {
    const core::CompensationStep& step = state.history[i];
    v1::CompensationStep* wire = out->add_history();
    wire->set_step(step.step);
    wire->set_error_m(step.error_m);
    wire->set_delta_z_m(step.delta_z_m);
    wire->set_closed_loop(step.closed_loop);
    wire->set_contacts(step.contacts);
  }
}

}  // namespace locus::proto
