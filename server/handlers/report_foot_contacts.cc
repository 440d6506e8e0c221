// ReportFootContacts: a step's feet, measured against the maps on a map worker, then the
// controller (server/compensation_service.h).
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

grpc::ServerUnaryReactor* TerrainMapService::ReportFootContacts(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  const auth::CallAccess access = AccessOf(context);
  auto* call =
      new internal::ParsedUnaryCall<v1::ReportFootContactsRequest, v1::ReportFootContactsResponse>(
          "ReportFootContacts", access.status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  // Contacts correct one source's maps: only a writer of that source may report them.
  if (absl::Status source = access.CheckSource("source_id", call->request().source_id());
      !source.ok()) {
    return internal::Reply(call, source);
  }
  return StartFootContactReport(call);
}

grpc::ServerUnaryReactor* TerrainMapService::StartFootContactReport(
    internal::ParsedUnaryCall<v1::ReportFootContactsRequest, v1::ReportFootContactsResponse>*
        call) {
  if (options_.compensation == nullptr) {
    return internal::Reply(call,
                           internal::NotServed("ReportFootContacts", "elevation compensation"));
  }
  absl::StatusOr<proto::ParsedFootContacts> contacts =
      proto::FootContactsFromProto(call->request());
  if (!contacts.ok()) return internal::Reply(call, contacts.status());
  if (absl::Status fresh =
          options_.compensation->CheckStepIsNew(contacts->source_id, contacts->step);
      !fresh.ok()) {
    return internal::Reply(call, fresh);
  }
  if (!work_.TryBegin()) {
    return internal::Reply(
        call, absl::UnavailableError(
                  "ReportFootContacts: locus-server is shutting down; retry when it is back"));
  }
  call->RunOnDone([this] { work_.End(); });
  const bool submitted = map_pool_->TrySubmit(
      [this, call, contacts = *std::move(contacts), corrections = CorrectionsInForce()] {
        // The maps under the feet carry the correction in force when the report came.
        absl::StatusOr<std::vector<double>> errors = FootElevationErrors(
            contacts, *image_queue_, options_.solver, options_.map_budget, corrections);
        if (!errors.ok()) {
          call->Reply(errors.status());
          return;
        }
        absl::StatusOr<core::CompensationStep> step =
            options_.compensation->RecordStep(contacts.source_id, contacts.step, *errors);
        if (!step.ok()) {
          call->Reply(step.status());
          return;
        }
        v1::ReportFootContactsResponse* response = call->response();
        response->set_accepted(step->contacts);
        for (double error : *errors) response->add_elevation_error_m(error);
        response->set_delta_z_m(step->delta_z_m);
        response->set_step_error_m(step->error_m);
        call->Reply(absl::OkStatus());
      });
  if (!submitted) {
    call->Reply(absl::ResourceExhaustedError(
        absl::StrCat("ReportFootContacts: the server's map queue is full (",
                     map_pool_->queue_capacity(), " requests waiting); retry later")));
  }
  return call;
}

}  // namespace locus::server
