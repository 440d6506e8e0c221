#include "server/terrain_map_service.h"

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "proto/conversions.h"
#include "server/internal/call_cancellation.h"
#include "server/internal/frame_stream_reactor.h"
#include "server/internal/map_job.h"
#include "server/internal/map_reply_limit.h"
#include "server/internal/raw_messages.h"
#include "server/internal/subimage_stream_reactor.h"
#include "server/status_conversion.h"

namespace locus::server {
namespace {

// A bidirectional call answered with a status, reading nothing.
class StatusOnlyBidiReactor final
    : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  explicit StatusOnlyBidiReactor(grpc::Status status) { Finish(std::move(status)); }
  void OnDone() override { delete this; }
};

// A server-streaming call answered with a status and no messages.
template <typename Response>
class StatusOnlyWriteReactor final : public grpc::ServerWriteReactor<Response> {
 public:
  explicit StatusOnlyWriteReactor(grpc::Status status) { this->Finish(std::move(status)); }
  void OnDone() override { delete this; }
};

// Answers `call` with `status` (its response when OK) and hands it back to
// gRPC, which owns it until OnDone.
template <typename Call>
grpc::ServerUnaryReactor* Reply(Call* call, const absl::Status& status) {
  call->Reply(status);
  return call;
}

// The request of a server-streaming call, parsed from its bytes.
template <typename Request>
absl::Status ParseStreamRequest(absl::string_view method, const grpc::ByteBuffer& bytes,
                                Request* request) {
  if (internal::ParseRawMessage(bytes, request)) return absl::OkStatus();
  return internal::UnparsableRequest(method, request->GetTypeName(), bytes.Length());
}

absl::Status NotYet(absl::string_view method, absl::string_view issue) {
  return absl::UnimplementedError(absl::StrCat(method, " arrives with the ", issue, " issue"));
}

}  // namespace

TerrainMapService::TerrainMapService(ImageQueue* image_queue, WorkerPool* ingest_pool,
                                     WorkerPool* map_pool, TerrainMapServiceOptions options)
    : image_queue_(image_queue),
      ingest_pool_(ingest_pool),
      map_pool_(map_pool),
      options_(options),
      watches_(options.max_watches) {}

auth::CallAccess TerrainMapService::AccessOf(const grpc::CallbackServerContext* context) const {
  return options_.authorizer == nullptr ? auth::CallAccess()
                                        : options_.authorizer->AccessOf(context);
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* TerrainMapService::StreamFrames(
    grpc::CallbackServerContext* context) {
  auth::CallAccess access = AccessOf(context);
  if (!access.status().ok()) return new StatusOnlyBidiReactor(ToGrpcStatus(access.status()));
  return new internal::FrameStreamReactor(image_queue_, ingest_pool_, &work_,
                                          options_.max_frames_in_flight_per_stream,
                                          std::move(access));
}

grpc::ServerUnaryReactor* TerrainMapService::GetElevationMap(grpc::CallbackServerContext* context,
                                                             const grpc::ByteBuffer* request_bytes,
                                                             grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::MapRequest, v1::ElevationMap>(
      "GetElevationMap", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(call->request());
  if (!parsed.ok()) return Reply(call, parsed.status());
  if (absl::Status fits = internal::CheckMapFitsReply(parsed->spec, options_.solver.max_cells,
                                                      options_.max_reply_bytes);
      !fits.ok()) {
    return Reply(call, fits);
  }
  absl::StatusOr<internal::MapJob> job = internal::SelectMapJob(
      *parsed, *image_queue_, options_.solver.band_margin_m, options_.map_budget);
  if (!job.ok()) return Reply(call, job.status());
  if (!work_.TryBegin()) {
    return Reply(call,
                 absl::UnavailableError(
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
        image_queue_->CountMapServed(built->map);
        image_queue_->CountSubimages(built->subimages, built->bytes_saved_by_subimaging);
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

void TerrainMapService::StartDraining() {
  work_.StartDraining();
  // Open watches are accepted work too: each ends (UNAVAILABLE) once its map
  // in progress is done, so AwaitIdle does not wait out the grace for them.
  watches_.DrainAll();
}

bool TerrainMapService::AwaitIdle(absl::Duration timeout) { return work_.AwaitIdle(timeout); }

grpc::ServerUnaryReactor* TerrainMapService::GetStats(grpc::CallbackServerContext* context,
                                                      const grpc::ByteBuffer* request_bytes,
                                                      grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::StatsRequest, v1::Stats>(
      "GetStats", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  v1::Stats* response = call->response();
  const ImageQueueCounters counters = image_queue_->counters();
  response->set_images_acquired(counters.images_acquired);
  response->set_frames_stored(counters.frames_stored);
  response->set_frames_refused(counters.frames_refused);
  response->set_maps_built(counters.maps_built);
  response->set_points_computed(counters.points_computed);
  response->set_subimages_transferred(counters.subimages_transferred);
  response->set_bytes_saved_by_subimaging(counters.bytes_saved_by_subimaging);
  return Reply(call, absl::OkStatus());
}

grpc::ServerWriteReactor<grpc::ByteBuffer>* TerrainMapService::GetSubimages(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes) {
  using StatusOnly = StatusOnlyWriteReactor<grpc::ByteBuffer>;
  if (const auth::CallAccess access = AccessOf(context); !access.status().ok()) {
    return new StatusOnly(ToGrpcStatus(access.status()));
  }
  v1::SubimageRequest request;
  if (absl::Status read = ParseStreamRequest("GetSubimages", *request_bytes, &request);
      !read.ok()) {
    return new StatusOnly(ToGrpcStatus(read));
  }
  absl::StatusOr<proto::ParsedSubimageRequest> parsed = proto::SubimageRequestFromProto(request);
  if (!parsed.ok()) return new StatusOnly(ToGrpcStatus(parsed.status()));
  if (!work_.TryBegin()) {
    return new StatusOnly(ToGrpcStatus(absl::UnavailableError(
        "GetSubimages: locus-server is shutting down; retry when it is back")));
  }
  SubimageQuery query;
  query.polygon = std::move(parsed->prism.polygon);
  query.band = parsed->prism.band;
  query.source_id = std::move(parsed->source_id);
  query.max_images = parsed->max_images;
  // Selected now (geometry only), so later frames do not change the answer;
  // the pixels are loaded by a worker.
  std::vector<FrameSubimage> selected = image_queue_->SelectSubimages(query).frames;
  auto* reactor = new internal::SubimageStreamReactor(image_queue_, &work_);
  const bool submitted =
      map_pool_->TrySubmit([this, context, reactor, selected = std::move(selected)]() mutable {
        if (context->IsCancelled()) {
          reactor->Fail(grpc::Status(grpc::StatusCode::CANCELLED,
                                     "GetSubimages cancelled before it started"));
          return;
        }
        reactor->Start(image_queue_->LoadSubimages(std::move(selected)));
      });
  if (!submitted) {
    reactor->Fail(ToGrpcStatus(absl::ResourceExhaustedError(
        absl::StrCat("GetSubimages: the server's map queue is full (", map_pool_->queue_capacity(),
                     " requests waiting); retry later"))));
  }
  return reactor;
}

grpc::ServerWriteReactor<grpc::ByteBuffer>* TerrainMapService::WatchElevationMap(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes) {
  using StatusOnly = StatusOnlyWriteReactor<grpc::ByteBuffer>;
  if (const auth::CallAccess access = AccessOf(context); !access.status().ok()) {
    return new StatusOnly(ToGrpcStatus(access.status()));
  }
  v1::MapRequest request;
  if (absl::Status read = ParseStreamRequest("WatchElevationMap", *request_bytes, &request);
      !read.ok()) {
    return new StatusOnly(ToGrpcStatus(read));
  }
  absl::StatusOr<proto::ParsedMapRequest> parsed = proto::MapRequestFromProto(request);
  if (!parsed.ok()) return new StatusOnly(ToGrpcStatus(parsed.status()));
  if (absl::Status fits = internal::CheckMapFitsReply(parsed->spec, options_.solver.max_cells,
                                                      options_.max_reply_bytes);
      !fits.ok()) {
    return new StatusOnly(ToGrpcStatus(fits));
  }
  if (!work_.TryBegin()) {
    return new StatusOnly(ToGrpcStatus(absl::UnavailableError(
        "WatchElevationMap: locus-server is shutting down; watch again when it is back")));
  }
  return new internal::MapWatchReactor(
      context, *std::move(parsed), image_queue_, map_pool_, &watch_timer_, &watches_, &work_,
      internal::MapWatchOptions{.min_interval = options_.watch_min_interval,
                                .solver = options_.solver,
                                .map_budget = options_.map_budget});
}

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
    return Reply(call, source);
  }
  return Reply(call, NotYet("ReportFootContacts", "elevation-error controller"));
}

grpc::ServerUnaryReactor* TerrainMapService::GetCompensation(grpc::CallbackServerContext* context,
                                                             const grpc::ByteBuffer* request_bytes,
                                                             grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::CompensationRequest, v1::Compensation>(
      "GetCompensation", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  return Reply(call, NotYet("GetCompensation", "elevation-error controller"));
}

grpc::ServerUnaryReactor* TerrainMapService::ConfigureCompensation(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::ConfigureCompensationRequest, v1::Compensation>(
      "ConfigureCompensation", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  return Reply(call, NotYet("ConfigureCompensation", "elevation-error controller"));
}

grpc::ServerUnaryReactor* TerrainMapService::GetCalibration(grpc::CallbackServerContext* context,
                                                            const grpc::ByteBuffer* request_bytes,
                                                            grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::CalibrationRequest, v1::Calibration>(
      "GetCalibration", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  return Reply(call, NotYet("GetCalibration", "calibration"));
}

grpc::ServerUnaryReactor* TerrainMapService::SetCalibration(grpc::CallbackServerContext* context,
                                                            const grpc::ByteBuffer* request_bytes,
                                                            grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::SetCalibrationRequest, v1::Calibration>(
      "SetCalibration", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  return Reply(call, NotYet("SetCalibration", "calibration"));
}

}  // namespace locus::server
