#include "proto/calibration_conversions.h"

#include <cmath>

#include "core/field_error.h"
#include "core/range_frame.h"
#include "core/status_macros.h"
#include "proto/conversions.h"

namespace locus::proto {

absl::StatusOr<ParsedCalibration> CalibrationFromProto(const v1::SetCalibrationRequest& request) {
  const v1::Calibration& wire = request.calibration();
  ParsedCalibration out;
  LOCUS_RETURN_IF_ERROR(core::ValidateSourceId(wire.source_id(), "calibration.source_id"));
  out.source_id = wire.source_id();
  LOCUS_ASSIGN_OR_RETURN(out.calibration.sensor_in_body,
                         PoseFromProto(wire.sensor_in_body(), "calibration.sensor_in_body"));
  const Eigen::Vector3d t = out.calibration.sensor_in_body.translation();
  for (int axis = 0; axis < 3; ++axis) {
    LOCUS_RETURN_IF_ERROR(core::CheckFieldInRange(t[axis], -core::kMaxOnBodyM, core::kMaxOnBodyM,
                                                  "m", "calibration.sensor_in_body.translation_m"));
  }
  LOCUS_RETURN_IF_ERROR(
      core::CheckFieldInRange(wire.accuracy_m(), 0.0, 10.0, "m", "calibration.accuracy_m"));
  if (wire.fitted_ns() < 0) return core::FieldError("calibration.fitted_ns", "must be >= 0");
  out.calibration.accuracy_m = wire.accuracy_m();
  out.calibration.fitted_ns = wire.fitted_ns();
  return out;
}

void CalibrationToProto(const std::string& source_id, const core::SensorCalibration& calibration,
                        v1::Calibration* out) {
  out->set_source_id(source_id);
  PoseToProto(calibration.sensor_in_body, out->mutable_sensor_in_body());
  out->set_accuracy_m(calibration.accuracy_m);
  out->set_fitted_ns(calibration.fitted_ns);
}

}  // namespace locus::proto
