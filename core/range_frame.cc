#include "core/range_frame.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"

namespace locus::core {
namespace {

absl::Status ValidateSamples(const std::vector<uint16_t>& samples, std::size_t expected,
                             absl::string_view field) {
  if (samples.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": expected ", expected,
                                                   " samples (rows x cols), got ", samples.size()));
  }
  // A branch-free maximum first (it vectorises); the offending index is
  // looked for only when there is one.
  uint16_t highest = 0;
  for (const uint16_t sample : samples) highest = std::max(highest, sample);
  if (highest <= kMaxCounts12Bit) return absl::OkStatus();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i] > kMaxCounts12Bit) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": sample ", i, " is ", samples[i], ", above the 12-bit maximum"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateRangeFrame(const RangeFrame& frame) {
  if (frame.source_id.empty()) {
    return absl::InvalidArgumentError("source_id: must not be empty");
  }
  LOCUS_RETURN_IF_ERROR(frame.scanner.Validate());
  LOCUS_RETURN_IF_ERROR(frame.conversion.Validate());
  const std::size_t pixels = static_cast<std::size_t>(frame.scanner.rows) * frame.scanner.cols;
  LOCUS_RETURN_IF_ERROR(ValidateSamples(frame.range_counts, pixels, "range_counts"));
  LOCUS_RETURN_IF_ERROR(ValidateSamples(frame.reflectance, pixels, "reflectance"));
  LOCUS_RETURN_IF_ERROR(ValidatePose(frame.robot.body_in_world, "robot.body_in_world"));
  LOCUS_RETURN_IF_ERROR(ValidatePose(frame.sensor_in_body, "sensor_in_body"));
  LOCUS_RETURN_IF_ERROR(ValidatePose(frame.sensor_in_world, "sensor_in_world"));
  for (int i = 0; i < kLegCount; ++i) {
    if (!frame.robot.legs[i].foot_in_body_m.allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("robot.legs[", i, "].foot_in_body: not finite"));
    }
  }
  if (!std::isfinite(frame.sensor_temperature_c)) {
    return absl::InvalidArgumentError("sensor_temperature_c: must be finite");
  }
  if (!PosesAgree(frame.robot.body_in_world * frame.sensor_in_body, frame.sensor_in_world,
                  kPoseAgreementTranslationM, kPoseAgreementRotationRad)) {
    return absl::InvalidArgumentError(
        "sensor_in_world: disagrees with robot.body_in_world * sensor_in_body");
  }
  return absl::OkStatus();
}

}  // namespace locus::core
