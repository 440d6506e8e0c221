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
#include "server/internal/frame_stream_reactor.h"
#include "server/status_conversion.h"

namespace locus::server {
namespace {

// A server-streaming call answered with a status and no messages.
template <typename Response>
class StatusOnlyWriteReactor final : public grpc::ServerWriteReactor<Response> {
 public:
  explicit StatusOnlyWriteReactor(grpc::Status status) { this->Finish(std::move(status)); }
  void OnDone() override { delete this; }
};

grpc::ServerUnaryReactor* FinishUnary(grpc::CallbackServerContext* context,
                                      const absl::Status& status) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(ToGrpcStatus(status));
  return reactor;
}

// A GetElevationMap call: holds one unit of the service's work from
// acceptance until gRPC is done with the call.
class MapReactor final : public grpc::ServerUnaryReactor {
 public:
  explicit MapReactor(internal::WorkTracker* work) : work_(work) {}
  void OnDone() override {
    work_->End();
    delete this;
  }

 private:
  internal::WorkTracker* const work_;
};

absl::Status NotYet(absl::string_view method, absl::string_view issue) {
  return absl::UnimplementedError(absl::StrCat(method, " arrives with the ", issue, " issue"));
}

// Everything a map computation needs, resolved on the gRPC thread.
struct MapJob {
  core::MapSpec spec;
  v1::ReferenceFrame reference_frame = v1::REFERENCE_FRAME_UNSPECIFIED;
  std::vector<std::shared_ptr<const core::PreprocessedFrame>> frames_newest_first;
};

absl::StatusOr<MapJob> PrepareMapJob(const v1::MapRequest& request, const ImageQueue& image_queue) {
  LOCUS_ASSIGN_OR_RETURN(proto::ParsedMapRequest parsed, proto::MapRequestFromProto(request));
  MapJob job;
  job.reference_frame = parsed.reference_frame;
  job.spec = std::move(parsed.spec);
  // The snapshot fixes the frames this map sees: frames arriving later
  // neither delay it nor change it.
  job.frames_newest_first = image_queue.Snapshot(parsed.source_id, job.spec.max_images);
  switch (parsed.reference_frame) {
    case v1::REFERENCE_FRAME_WORLD:
      job.spec.map_in_world = core::Pose3::Identity();
      break;
    case v1::REFERENCE_FRAME_BODY_CURRENT:
      if (job.frames_newest_first.empty()) {
        return absl::FailedPreconditionError(absl::StrCat(
            "reference_frame: BODY_CURRENT needs a stored frame",
            parsed.source_id.empty() ? std::string()
                                     : absl::StrCat(" of source_id '", parsed.source_id, "'"),
            ", and there is none"));
      }
      job.spec.map_in_world = job.frames_newest_first.front()->frame.robot.body_in_world;
      break;
    case v1::REFERENCE_FRAME_BODY_AT:
    case v1::REFERENCE_FRAME_CUSTOM:
      break;  // the parsed spec carries pose_in_world
    default:
      return absl::InvalidArgumentError(absl::StrCat("reference_frame: unsupported value ",
                                                     static_cast<int>(parsed.reference_frame)));
  }
  return job;
}

}  // namespace

TerrainMapService::TerrainMapService(ImageQueue* image_queue, WorkerPool* ingest_pool,
                                     WorkerPool* map_pool, TerrainMapServiceOptions options)
    : image_queue_(image_queue),
      ingest_pool_(ingest_pool),
      map_pool_(map_pool),
      options_(options) {}

grpc::ServerBidiReactor<v1::Frame, v1::FrameAck>* TerrainMapService::StreamFrames(
    grpc::CallbackServerContext* /*context*/) {
  return new internal::FrameStreamReactor(image_queue_, ingest_pool_, &work_,
                                          options_.max_frames_in_flight_per_stream);
}

grpc::ServerUnaryReactor* TerrainMapService::GetElevationMap(grpc::CallbackServerContext* context,
                                                             const v1::MapRequest* request,
                                                             v1::ElevationMap* response) {
  absl::StatusOr<MapJob> job = PrepareMapJob(*request, *image_queue_);
  if (!job.ok()) return FinishUnary(context, job.status());
  if (!work_.TryBegin()) {
    return FinishUnary(context, absl::UnavailableError(
                                    "GetElevationMap: locus-server is shutting down; retry when "
                                    "it is back"));
  }

  auto* reactor = new MapReactor(&work_);
  const bool submitted =
      map_pool_->TrySubmit([this, context, reactor, response, job = *std::move(job)]() {
        if (context->IsCancelled()) {
          reactor->Finish(grpc::Status(grpc::StatusCode::CANCELLED,
                                       "GetElevationMap cancelled before it started"));
          return;
        }
        std::vector<const core::PreprocessedFrame*> frames;
        frames.reserve(job.frames_newest_first.size());
        for (const auto& frame : job.frames_newest_first) frames.push_back(frame.get());
        const core::LocusSolver solver(options_.solver);
        absl::StatusOr<core::ElevationMap> map = solver.Solve(job.spec, frames);
        if (!map.ok()) {
          reactor->Finish(ToGrpcStatus(map.status()));
          return;
        }
        proto::ElevationMapToProto(*map, job.reference_frame, response);
        image_queue_->CountMapServed(*map);
        reactor->Finish(grpc::Status::OK);
      });
  if (!submitted) {
    reactor->Finish(ToGrpcStatus(absl::ResourceExhaustedError(
        absl::StrCat("GetElevationMap: the server's map queue is full (",
                     map_pool_->queue_capacity(), " requests waiting); retry later"))));
  }
  return reactor;
}

void TerrainMapService::StartDraining() { work_.StartDraining(); }

bool TerrainMapService::AwaitIdle(absl::Duration timeout) { return work_.AwaitIdle(timeout); }

grpc::ServerUnaryReactor* TerrainMapService::GetStats(grpc::CallbackServerContext* context,
                                                      const v1::StatsRequest* /*request*/,
                                                      v1::Stats* response) {
  const ImageQueueCounters counters = image_queue_->counters();
  response->set_images_acquired(counters.images_acquired);
  response->set_frames_stored(counters.frames_stored);
  response->set_frames_refused(counters.frames_refused);
  response->set_maps_built(counters.maps_built);
  response->set_points_computed(counters.points_computed);
  response->set_subimages_transferred(0);
  response->set_bytes_saved_by_subimaging(0);
  return FinishUnary(context, absl::OkStatus());
}

grpc::ServerWriteReactor<v1::Subimage>* TerrainMapService::GetSubimages(
    grpc::CallbackServerContext* /*context*/, const v1::SubimageRequest* /*request*/) {
  return new StatusOnlyWriteReactor<v1::Subimage>(
      ToGrpcStatus(NotYet("GetSubimages", "Image Queue Manager")));
}

grpc::ServerWriteReactor<v1::ElevationMap>* TerrainMapService::WatchElevationMap(
    grpc::CallbackServerContext* /*context*/, const v1::MapRequest* /*request*/) {
  return new StatusOnlyWriteReactor<v1::ElevationMap>(
      ToGrpcStatus(NotYet("WatchElevationMap", "Local Terrain Mapper")));
}

grpc::ServerUnaryReactor* TerrainMapService::ReportFootContacts(
    grpc::CallbackServerContext* context, const v1::ReportFootContactsRequest* /*request*/,
    v1::ReportFootContactsResponse* /*response*/) {
  return FinishUnary(context, NotYet("ReportFootContacts", "elevation-error controller"));
}

grpc::ServerUnaryReactor* TerrainMapService::GetCompensation(
    grpc::CallbackServerContext* context, const v1::CompensationRequest* /*request*/,
    v1::Compensation* /*response*/) {
  return FinishUnary(context, NotYet("GetCompensation", "elevation-error controller"));
}

grpc::ServerUnaryReactor* TerrainMapService::ConfigureCompensation(
    grpc::CallbackServerContext* context, const v1::ConfigureCompensationRequest* /*request*/,
    v1::Compensation* /*response*/) {
  return FinishUnary(context, NotYet("ConfigureCompensation", "elevation-error controller"));
}

grpc::ServerUnaryReactor* TerrainMapService::GetCalibration(
    grpc::CallbackServerContext* context, const v1::CalibrationRequest* /*request*/,
    v1::Calibration* /*response*/) {
  return FinishUnary(context, NotYet("GetCalibration", "calibration"));
}

grpc::ServerUnaryReactor* TerrainMapService::SetCalibration(
    grpc::CallbackServerContext* context, const v1::SetCalibrationRequest* /*request*/,
    v1::Calibration* /*response*/) {
  return FinishUnary(context, NotYet("SetCalibration", "calibration"));
}

}  // namespace locus::server
