#include "core/range_frame.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/field_error.h"
#include "core/status_macros.h"

namespace locus::core {
namespace {

absl::Status ValidateSamples(const std::vector<uint16_t>& samples, std::size_t expected,
                             absl::string_view field) {
  if (samples.size() != expected) {
    return FieldError(
        field, absl::StrCat("expected ", expected, " samples (rows x cols), got ", samples.size()));
  }
  // A branch-free maximum first (it vectorises); the offending index is
  // looked for only when there is one.
  uint16_t highest = 0;
  for (const uint16_t sample : samples) highest = std::max(highest, sample);
  if (highest <= kMaxCounts12Bit) return absl::OkStatus();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i] > kMaxCounts12Bit) {
      return FieldError(
          field, absl::StrCat("sample ", i, " is ", samples[i], ", above the 12-bit maximum"));
    }
  }
  return absl::OkStatus();
}

bool IsSourceIdCharacter(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '_' || c == '.' || c == ':';
}

// Each component of `v` within +-limit_m.
absl::Status CheckWithin(const Eigen::Vector3d& v, double limit_m, absl::string_view field) {
  for (int axis = 0; axis < 3; ++axis) {
    LOCUS_RETURN_IF_ERROR(CheckFieldInRange(v[axis], -limit_m, limit_m, "m", field));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateSourceId(absl::string_view source_id, absl::string_view field) {
  if (source_id.empty() || source_id.size() > kMaxSourceIdLength) {
    return FieldError(field, absl::StrCat("must be 1 to ", kMaxSourceIdLength,
                                          " characters long, got ", source_id.size()));
  }
  for (std::size_t i = 0; i < source_id.size(); ++i) {
    if (!IsSourceIdCharacter(source_id[i])) {
      return FieldError(field,
                        absl::StrCat("character ", i, " (byte ",
                                     static_cast<int>(static_cast<unsigned char>(source_id[i])),
                                     ") is not a letter, a digit or one of \"-_.:\""));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateRangeFrame(const RangeFrame& frame) {
  if (frame.source_id.empty()) return FieldError("source_id", "must not be empty");
  LOCUS_RETURN_IF_ERROR(frame.scanner.Validate());
  LOCUS_RETURN_IF_ERROR(frame.conversion.Validate());
  const std::size_t pixels = static_cast<std::size_t>(frame.scanner.rows) * frame.scanner.cols;
  LOCUS_RETURN_IF_ERROR(ValidateSamples(frame.range_counts, pixels, "range_counts"));
  LOCUS_RETURN_IF_ERROR(ValidateSamples(frame.reflectance, pixels, "reflectance"));
  LOCUS_RETURN_IF_ERROR(ValidatePose(frame.robot.body_in_world, "robot.body_in_world"));
  LOCUS_RETURN_IF_ERROR(ValidatePose(frame.sensor_in_body, "sensor_in_body"));
  LOCUS_RETURN_IF_ERROR(ValidatePose(frame.sensor_in_world, "sensor_in_world"));
  for (std::size_t i = 0; i < frame.robot.legs.size(); ++i) {
    const LegState& leg = frame.robot.legs[i];
    if (!leg.foot_in_body_m.allFinite()) {
      return FieldError(absl::StrCat("robot.legs[", i, "].foot_in_body_m"), "not finite");
    }
    if (!leg.hip_in_body_m.allFinite()) {
      return FieldError(absl::StrCat("robot.legs[", i, "].hip_in_body_m"), "not finite");
    }
    if (!std::isfinite(leg.radius_m)) {
      return FieldError(absl::StrCat("robot.legs[", i, "].radius_m"), "not finite");
    }
  }
  if (!std::isfinite(frame.sensor_temperature_c)) {
    return FieldError("sensor_temperature_c", "must be finite");
  }
  if (!PosesAgree(frame.robot.body_in_world * frame.sensor_in_body, frame.sensor_in_world,
                  kPoseAgreementTranslationM, kPoseAgreementRotationRad)) {
    return FieldError("sensor_in_world", "disagrees with robot.body_in_world * sensor_in_body");
  }
  return absl::OkStatus();
}

absl::Status ValidateNewFrame(const RangeFrame& frame) {
  LOCUS_RETURN_IF_ERROR(ValidateSourceId(frame.source_id, "source_id"));
  if (frame.acquired_ns <= 0) {
    return FieldError("acquired_ns", absl::StrCat("must be > 0 (ns since the Unix epoch), got ",
                                                  frame.acquired_ns));
  }
  // Before the consistency checks: a scanner far off the body also makes
  // the poses disagree, and the field to name is sensor_in_body.
  LOCUS_RETURN_IF_ERROR(
      CheckWithin(frame.sensor_in_body.translation(), kMaxOnBodyM, "sensor_in_body.translation_m"));
  if (frame.robot.legs.size() > static_cast<std::size_t>(kMaxLegCount)) {
    return FieldError("robot.legs", absl::StrCat("at most ", kMaxLegCount, " legs, got ",
                                                 frame.robot.legs.size()));
  }
  for (std::size_t i = 0; i < frame.robot.legs.size(); ++i) {
    const LegState& leg = frame.robot.legs[i];
    const std::string field = absl::StrCat("robot.legs[", i, "]");
    LOCUS_RETURN_IF_ERROR(
        CheckWithin(leg.foot_in_body_m, kMaxOnBodyM, absl::StrCat(field, ".foot_in_body_m")));
    LOCUS_RETURN_IF_ERROR(
        CheckWithin(leg.hip_in_body_m, kMaxOnBodyM, absl::StrCat(field, ".hip_in_body_m")));
    LOCUS_RETURN_IF_ERROR(CheckFieldInRange(leg.radius_m, 0.0, kMaxLegRadiusM, "m",
                                            absl::StrCat(field, ".radius_m")));
  }
  LOCUS_RETURN_IF_ERROR(CheckFieldInRange(frame.sensor_temperature_c, kMinSensorTemperatureC,
                                          kMaxSensorTemperatureC, "degrees C",
                                          "sensor_temperature_c"));
  return ValidateRangeFrame(frame);
}

}  // namespace locus::core
