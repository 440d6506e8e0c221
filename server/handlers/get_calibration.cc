// GetCalibration: a source's scanner-to-body calibration (server/calibration_service.h).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/range_frame.h"
#include "proto/calibration_conversions.h"
#include "server/internal/call_replies.h"
#include "server/internal/raw_messages.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerUnaryReactor* TerrainMapService::GetCalibration(grpc::CallbackServerContext* context,
                                                            const grpc::ByteBuffer* request_bytes,
                                                            grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::CalibrationRequest, v1::Calibration>(
      "GetCalibration", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  if (options_.calibration == nullptr) {
    return internal::Reply(call, internal::NotServed("GetCalibration", "calibrations"));
  }
  const std::string& source_id = call->request().source_id();
  if (absl::Status valid = core::ValidateSourceId(source_id, "source_id"); !valid.ok()) {
    return internal::Reply(call, valid);
  }
  const std::optional<core::SensorCalibration> calibration = options_.calibration->Get(source_id);
  if (!calibration.has_value()) {
    return internal::Reply(
        call, absl::NotFoundError(absl::StrCat(
                  "GetCalibration: no calibration was set for source_id '", source_id, "'")));
  }
  proto::CalibrationToProto(source_id, *calibration, call->response());
  return internal::Reply(call, absl::OkStatus());
}

}  // namespace locus::server
