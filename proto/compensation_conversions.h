#ifndef LOCUS_PROTO_COMPENSATION_CONVERSIONS_H_
#define LOCUS_PROTO_COMPENSATION_CONVERSIONS_H_

// Wire <-> core for the elevation-error compensation RPCs
// (ReportFootContacts, GetCompensation, ConfigureCompensation).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "core/elevation_compensation.h"
#include "locus/v1/terrain_map_service.pb.h"

namespace locus::proto {

// At most this many feet in one report.
inline constexpr int kMaxFootContacts = 64;

struct ParsedFootContacts {
  std::string source_id;
  uint64_t step = 0;
  std::vector<Eigen::Vector3d> feet_in_world_m;
};

// INVALID_ARGUMENT naming the field (core::FieldError): source_id not valid
// (core::ValidateSourceId), no contact or more than kMaxFootContacts
// (`contacts`), a position not finite or beyond +-kMaxCoordinateM
// (`contacts[i].foot_in_world_m.z`), step 0 (`step`).
absl::StatusOr<ParsedFootContacts> FootContactsFromProto(
    const v1::ReportFootContactsRequest& request);

struct ParsedCompensationConfig {
  std::string source_id;
  std::optional<bool> closed_loop;
  std::optional<core::CompensationGains> gains;  // the current ones with the request's set
  bool reset = false;
};

// The request applied over the source's `current` gains: INVALID_ARGUMENT
// naming the field for a bad source_id or gains
// (core::ValidateCompensationGains).
absl::StatusOr<ParsedCompensationConfig> CompensationConfigFromProto(
    const v1::ConfigureCompensationRequest& request, const core::CompensationGains& current);

// The source's controller as the wire says it, with the newest `max_history`
// steps of its history (0: all).
void CompensationToProto(const std::string& source_id, const core::CompensationState& state,
                         uint32_t max_history, v1::Compensation* out);

}  // namespace locus::proto

#endif  // LOCUS_PROTO_COMPENSATION_CONVERSIONS_H_
