#ifndef LOCUS_PROTO_CALIBRATION_CONVERSIONS_H_
#define LOCUS_PROTO_CALIBRATION_CONVERSIONS_H_

// Wire <-> core for GetCalibration / SetCalibration (scanner-to-body
// calibration, paper section 3).

#include <string>

#include "absl/status/statusor.h"
#include "core/calibration_fit.h"
#include "locus/v1/terrain_map_service.pb.h"

namespace locus::proto {

struct ParsedCalibration {
  std::string source_id;
  core::SensorCalibration calibration;
};

// INVALID_ARGUMENT naming the field: calibration.source_id not valid,
// calibration.sensor_in_body not a valid pose or its translation beyond
// +-kMaxOnBodyM, calibration.accuracy_m not finite in [0, 10] m,
// calibration.fitted_ns negative.
absl::StatusOr<ParsedCalibration> CalibrationFromProto(const v1::SetCalibrationRequest& request);

void CalibrationToProto(const std::string& source_id, const core::SensorCalibration& calibration,
                        v1::Calibration* out);

}  // namespace locus::proto

#endif  // LOCUS_PROTO_CALIBRATION_CONVERSIONS_H_
