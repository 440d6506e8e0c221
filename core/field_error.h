#ifndef LOCUS_CORE_FIELD_ERROR_H_
#define LOCUS_CORE_FIELD_ERROR_H_

// A refused input names the wire field it refuses twice: in the message, for
// people, and as a payload, for programs (the server sends it on as a
// google.rpc.BadRequest field violation; the client library reads it back).

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace locus::core {

// The payload type URL under which a status records its field path.
inline constexpr absl::string_view kFieldViolationPayloadUrl = "locus.v1/field-violation";

// INVALID_ARGUMENT "<field>: <description>", recording `field` (a wire field
// path such as "range_conversion.range_stddev_m" or "polygon[3]").
absl::Status FieldError(absl::string_view field, absl::string_view description);

// The field path a status records (see FieldError), if any.
std::optional<std::string> ViolatedField(const absl::Status& status);

// OK when `value` is finite and within [min, max]; otherwise FieldError
// "<field>: must be in [min, max] <unit>, got <value>".
absl::Status CheckFieldInRange(double value, double min, double max, absl::string_view unit,
                               absl::string_view field);

}  // namespace locus::core

#endif  // LOCUS_CORE_FIELD_ERROR_H_
