// SetCalibration: a new scanner calibration.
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
  return internal::Reply(call, internal::NotYet("SetCalibration", "calibration"));
}

}  // namespace locus::server
