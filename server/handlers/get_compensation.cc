// GetCompensation: a source's elevation-error controller and its history.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/range_frame.h"
#include "proto/compensation_conversions.h"
#include "server/internal/call_replies.h"
#include "server/internal/raw_messages.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerUnaryReactor* TerrainMapService::GetCompensation(grpc::CallbackServerContext* context,
                                                             const grpc::ByteBuffer* request_bytes,
                                                             grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::CompensationRequest, v1::Compensation>(
      "GetCompensation", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  if (options_.compensation == nullptr) {
    return internal::Reply(call, internal::NotServed("GetCompensation", "elevation compensation"));
  }
  const std::string& source_id = call->request().source_id();
  if (absl::Status valid = core::ValidateSourceId(source_id, "source_id"); !valid.ok()) {
    return internal::Reply(call, valid);
  }
  proto::CompensationToProto(source_id, options_.compensation->State(source_id),
                             call->request().max_history(), call->response());
  return internal::Reply(call, absl::OkStatus());
}

}  // namespace locus::server
