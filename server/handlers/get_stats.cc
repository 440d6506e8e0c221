// GetStats: the Image Queue Manager's counters (the paper's Table 1), the
// server's version and uptime, the cache and the queues.
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "program/version.h"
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
  response->set_server_version(
      absl::StrCat(program::LocusVersion(), " (git ", program::GitRevision(), ")"));
  response->set_uptime_s(absl::ToDoubleSeconds(absl::Now() - started_));
  response->set_frames_held(image_queue_->size());
  const FrameCacheUsage cache = image_queue_->cache_usage();
  response->set_cache_bytes(cache.bytes);
  response->set_cache_budget_bytes(cache.budget_bytes);
  response->set_cache_frames(cache.frames);
  response->set_cache_hits(cache.hits);
  response->set_cache_misses(cache.misses);
  response->set_map_queue_depth(map_pool_->queued());
  response->set_maps_running(map_pool_->running());
  response->set_map_queue_capacity(map_pool_->queue_capacity());
  response->set_ingest_queue_depth(ingest_pool_->queued());
  response->set_ingest_queue_capacity(ingest_pool_->queue_capacity());
  // Refused by the admission (the work queued ahead) or by a full map queue.
  response->set_maps_shed(map_admission_.refused() + map_pool_->refused());
  response->set_frames_shed(ingest_pool_->refused());
  return internal::Reply(call, absl::OkStatus());
}

}  // namespace locus::server
