// ConfigureCompensation: open or closed loop, gains, reset (admin); stored on an ingest worker.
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

grpc::ServerUnaryReactor* TerrainMapService::ConfigureCompensation(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::ConfigureCompensationRequest, v1::Compensation>(
      "ConfigureCompensation", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  if (options_.compensation == nullptr) {
    return internal::Reply(call,
                           internal::NotServed("ConfigureCompensation", "elevation compensation"));
  }
  const std::string& source_id = call->request().source_id();
  if (absl::Status valid = core::ValidateSourceId(source_id, "source_id"); !valid.ok()) {
    return internal::Reply(call, valid);
  }
  absl::StatusOr<proto::ParsedCompensationConfig> config = proto::CompensationConfigFromProto(
      call->request(), options_.compensation->State(source_id).gains);
  if (!config.ok()) return internal::Reply(call, config.status());
  if (!work_.TryBegin()) {
    return internal::Reply(
        call, absl::UnavailableError(
                  "ConfigureCompensation: locus-server is shutting down; retry later"));
  }
  call->RunOnDone([this] { work_.End(); });
  // The store writes (synced) on an ingest worker, not on a gRPC thread.
  const bool submitted = ingest_pool_->TrySubmit([this, call, config = *std::move(config)] {
    absl::StatusOr<core::CompensationState> state = options_.compensation->Configure(config);
    if (!state.ok()) {
      call->Reply(state.status());
      return;
    }
    proto::CompensationToProto(config.source_id, *state, /*max_history=*/1, call->response());
    call->response()->clear_history();
    call->Reply(absl::OkStatus());
  });
  if (!submitted) {
    call->Reply(absl::ResourceExhaustedError(
        "ConfigureCompensation: the server's ingest queue is full; retry later"));
  }
  return call;
}

}  // namespace locus::server
