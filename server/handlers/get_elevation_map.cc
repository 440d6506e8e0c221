// GetElevationMap: checked and selected on the gRPC thread, built on a map worker.
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/grid_geometry.h"
#include "proto/conversions.h"
#include "server/internal/call_cancellation.h"
#include "server/internal/call_replies.h"
#include "server/internal/map_job.h"
#include "server/internal/map_reply_limit.h"
#include "server/internal/raw_messages.h"
#include "server/map_admission.h"
#include "server/terrain_map_service.h"

namespace locus::server {
namespace {

// The cells of the grid the solver will lay over the spec's polygon (its
// size was checked against the limits before).
int64_t MapCells(const core::MapSpec& spec, int64_t max_cells) {
  const absl::StatusOr<core::GridGeometry> grid =
      core::GridCoveringPolygon(spec.polygon, spec.resolution_m, max_cells);
  return grid.ok() ? int64_t{grid->rows} * grid->cols : 0;
}

}  // namespace

grpc::ServerUnaryReactor* TerrainMapService::GetElevationMap(grpc::CallbackServerContext* context,
                                                             const grpc::ByteBuffer* request_bytes,
                                                             grpc::ByteBuffer* response_bytes) {
  absl::Status access = AccessOf(context).status();
  // Under overload the refusal comes before parsing: it must cost little.
  if (access.ok()) access = SheddingRefusal(context, map_admission_.CheckOpen("GetElevationMap"));
  auto* call = new internal::ParsedUnaryCall<v1::MapRequest, v1::ElevationMap>(
      "GetElevationMap", access, *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(call->request());
  if (!parsed.ok()) return internal::Reply(call, parsed.status());
  if (absl::Status fits = internal::CheckMapFitsReply(parsed->spec, options_.solver.max_cells,
                                                      options_.max_reply_bytes);
      !fits.ok()) {
    return internal::Reply(call, fits);
  }
  absl::StatusOr<internal::MapJob> job =
      internal::SelectMapJob(*parsed, *image_queue_, options_.solver.band_margin_m,
                             options_.map_budget, CorrectionsInForce());
  if (!job.ok()) return internal::Reply(call, job.status());
  const uint64_t units =
      MapWorkUnits(MapCells(job->spec, options_.solver.max_cells), job->ExpectedFrames());
  if (absl::Status admitted = map_admission_.Admit("GetElevationMap", units); !admitted.ok()) {
    return internal::Reply(call, SheddingRefusal(context, admitted));
  }
  if (!work_.TryBegin()) {
    map_admission_.Leave(units);
    return internal::Reply(
        call, absl::UnavailableError(
                  "GetElevationMap: locus-server is shutting down; retry when it is back"));
  }
  // The call holds one unit of the service's work until gRPC is done with it.
  call->RunOnDone([this] { work_.End(); });

  const bool submitted =
      map_pool_->TrySubmit([this, context, call, units, job = *std::move(job)]() mutable {
        map_admission_.Leave(units);
        if (context->IsCancelled()) {
          call->Reply(absl::CancelledError("GetElevationMap cancelled before it started"));
          return;
        }
        // Pixels are read here, on the worker, batch by batch: a cache miss
        // reads the store.
        core::LocusSolverOptions solver = options_.solver;
        solver.cancellation = internal::CallCancellation(context, "GetElevationMap");
        const absl::Time start = absl::Now();
        absl::StatusOr<internal::BuiltMap> built = internal::BuildMap(job, *image_queue_, solver);
        map_admission_.Record(units, absl::Now() - start);
        if (!built.ok()) {
          call->Reply(built.status());
          return;
        }
        proto::ElevationMapToProto(built->map, job.reference_frame, call->response());
        internal::SetCorrectionStatistics(*built, call->response()->mutable_stats());
        image_queue_->stats().CountMapServed(built->map);
        image_queue_->stats().CountSubimages(built->subimages, built->bytes_saved_by_subimaging);
        // Serialized here, on the worker, not on a gRPC thread.
        call->Reply(absl::OkStatus());
      });
  if (!submitted) {
    map_admission_.Leave(units);
    call->Reply(absl::ResourceExhaustedError(
        absl::StrCat("GetElevationMap: the server's map queue is full (",
                     map_pool_->queue_capacity(), " requests waiting); retry later")));
  }
  return call;
}

}  // namespace locus::server
