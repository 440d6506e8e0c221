// GetStats: the Image Queue Manager's counters (the paper's Table 1).
#include "server/internal/call_replies.h"
#include "server/internal/raw_messages.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerUnaryReactor* TerrainMapService::GetStats(grpc::CallbackServerContext* context,
                                                      const grpc::ByteBuffer* request_bytes,
                                                      grpc::ByteBuffer* response_bytes) {
  auto* call = new internal::ParsedUnaryCall<v1::StatsRequest, v1::Stats>(
      "GetStats", AccessOf(context).status(), *request_bytes, response_bytes);
  if (!call->parsed()) return call;
  v1::Stats* response = call->response();
  const ServiceCounters counters = image_queue_->stats().counters();
  response->set_images_acquired(counters.images_acquired);
  response->set_frames_stored(counters.frames_stored);
  response->set_frames_refused(counters.frames_refused);
  response->set_maps_built(counters.maps_built);
  response->set_points_computed(counters.points_computed);
  response->set_subimages_transferred(counters.subimages_transferred);
  response->set_bytes_saved_by_subimaging(counters.bytes_saved_by_subimaging);
  return internal::Reply(call, absl::OkStatus());
}

}  // namespace locus::server
