// GetSubimages: selected on the gRPC thread, loaded on a map worker.
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "proto/conversions.h"
#include "server/internal/call_replies.h"
#include "server/internal/subimage_stream_reactor.h"
#include "server/status_conversion.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerWriteReactor<grpc::ByteBuffer>* TerrainMapService::GetSubimages(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes) {
  using StatusOnly = internal::StatusOnlyWriteReactor<grpc::ByteBuffer>;
  if (const auth::CallAccess access = AccessOf(context); !access.status().ok()) {
    return new StatusOnly(ToGrpcStatus(access.status()));
  }
  v1::SubimageRequest request;
  if (absl::Status read = internal::ParseStreamRequest("GetSubimages", *request_bytes, &request);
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

}  // namespace locus::server
