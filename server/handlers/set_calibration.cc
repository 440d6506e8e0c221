// SetCalibration: stores a source's calibration (admin) on an ingest worker.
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

grpc::ServerUnaryReactor* TerrainMapService::SetCalibration(grpc::CallbackServerContext* context,
                                                            const grpc::ByteBuffer* request_bytes,
                                                            grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::SetCalibrationRequest, v1::Calibration>(
      "SetCalibration", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  if (options_.calibration == nullptr) {
    return internal::Reply(call, internal::NotServed("SetCalibration", "calibrations"));
  }
  absl::StatusOr<proto::ParsedCalibration> parsed = proto::CalibrationFromProto(call->request());
  if (!parsed.ok()) return internal::Reply(call, parsed.status());
  if (!work_.TryBegin()) {
    return internal::Reply(
        call, absl::UnavailableError("SetCalibration: locus-server is shutting down; retry later"));
  }
  call->RunOnDone([this] { work_.End(); });
  const bool submitted = ingest_pool_->TrySubmit([this, call, parsed = *std::move(parsed)] {
    if (absl::Status set = options_.calibration->Set(parsed.source_id, parsed.calibration);
        !set.ok()) {
      call->Reply(set);
      return;
    }
    proto::CalibrationToProto(parsed.source_id, parsed.calibration, call->response());
    call->Reply(absl::OkStatus());
  });
  if (!submitted) {
    call->Reply(absl::ResourceExhaustedError(
        "SetCalibration: the server's ingest queue is full; retry later"));
  }
  return call;
}

}  // namespace locus::server
