// GetElevationMap: checked and selected on the gRPC thread, built on a map worker.
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "proto/conversions.h"
#include "server/internal/call_cancellation.h"
#include "server/internal/call_replies.h"
#include "server/internal/map_job.h"
#include "server/internal/map_reply_limit.h"
#include "server/internal/raw_messages.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerUnaryReactor* TerrainMapService::GetElevationMap(grpc::CallbackServerContext* context,
                                                             const grpc::ByteBuffer* request_bytes,
                                                             grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::MapRequest, v1::ElevationMap>(
      "GetElevationMap", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(call->request());
  if (!parsed.ok()) return internal::Reply(call, parsed.status());
  if (absl::Status fits = internal::CheckMapFitsReply(parsed->spec, options_.solver.max_cells,
                                                      options_.max_reply_bytes);
      !fits.ok()) {
    return internal::Reply(call, fits);
  }
  absl::StatusOr<internal::MapJob> job = internal::SelectMapJob(
      *parsed, *image_queue_, options_.solver.band_margin_m, options_.map_budget);
  if (!job.ok()) return internal::Reply(call, job.status());
  if (!work_.TryBegin()) {
    return internal::Reply(
        call, absl::UnavailableError(
                  "GetElevationMap: locus-server is shutting down; retry when it is back"));
  }
  // The call holds one unit of the service's work until gRPC is done with it.
  call->RunOnDone([this] { work_.End(); });

  const bool submitted =
      map_pool_->TrySubmit([this, context, call, job = *std::move(job)]() mutable {
        if (context->IsCancelled()) {
          call->Reply(absl::CancelledError("GetElevationMap cancelled before it started"));
          return;
        }
        // Pixels are read here, on the worker, batch by batch: a cache miss
        // reads the store.
        core::LocusSolverOptions solver = options_.solver;
        solver.cancellation = internal::CallCancellation(context, "GetElevationMap");
        absl::StatusOr<internal::BuiltMap> built = internal::BuildMap(job, *image_queue_, solver);
        if (!built.ok()) {
          call->Reply(built.status());
          return;
        }
        proto::ElevationMapToProto(built->map, job.reference_frame, call->response());
        image_queue_->stats().CountMapServed(built->map);
        image_queue_->stats().CountSubimages(built->subimages, built->bytes_saved_by_subimaging);
        // Serialized here, on the worker, not on a gRPC thread.
        call->Reply(absl::OkStatus());
      });
  if (!submitted) {
    call->Reply(absl::ResourceExhaustedError(
        absl::StrCat("GetElevationMap: the server's map queue is full (",
                     map_pool_->queue_capacity(), " requests waiting); retry later")));
  }
  return call;
}

}  // namespace locus::server
