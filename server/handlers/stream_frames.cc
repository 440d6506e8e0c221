// StreamFrames: frames in, one ack each (internal/frame_stream_reactor.h).
#include <utility>

#include "server/internal/call_replies.h"
#include "server/internal/frame_stream_reactor.h"
#include "server/status_conversion.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* TerrainMapService::StreamFrames(
    grpc::CallbackServerContext* context) {
  auth::CallAccess access = AccessOf(context);
  if (!access.status().ok())
    return new internal::StatusOnlyBidiReactor(ToGrpcStatus(access.status()));
  return new internal::FrameStreamReactor(image_queue_, ingest_pool_, &work_,
                                          options_.max_frames_in_flight_per_stream,
                                          std::move(access));
}

}  // namespace locus::server
