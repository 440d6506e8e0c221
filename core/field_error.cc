#include "core/field_error.h"

#include <cmath>

#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/types/optional.h"

namespace locus::core {

absl::Status FieldError(absl::string_view field, absl::string_view description) {
  absl::Status status = absl::InvalidArgumentError(absl::StrCat(field, ": ", description));
  status.SetPayload(kFieldViolationPayloadUrl, absl::Cord(field));
  return status;
}

std::optional<std::string> ViolatedField(const absl::Status& status) {
  const absl::optional<absl::Cord> field = status.GetPayload(kFieldViolationPayloadUrl);
  if (!field) return std::nullopt;
  return std::string(*field);
}

absl::Status CheckFieldInRange(double value, double min, double max, absl::string_view unit,
                               absl::string_view field) {
  if (std::isfinite(value) && value >= min && value <= max) return absl::OkStatus();
  return FieldError(field,
                    absl::StrCat("must be in [", min, ", ", max, "] ", unit, ", got ", value));
}

}  // namespace locus::core
