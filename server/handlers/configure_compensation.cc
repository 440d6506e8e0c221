// ConfigureCompensation: the elevation-error controller's settings.
#include "server/internal/call_replies.h"
#include "server/internal/raw_messages.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerUnaryReactor* TerrainMapService::ConfigureCompensation(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::ConfigureCompensationRequest, v1::Compensation>(
      "ConfigureCompensation", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  return internal::Reply(call,
                         internal::NotYet("ConfigureCompensation", "elevation-error controller"));
}

}  // namespace locus::server
