// WatchElevationMap: checked here, run by internal/map_watch_reactor.
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "proto/conversions.h"
#include "server/internal/call_replies.h"
#include "server/internal/map_reply_limit.h"
#include "server/internal/map_watch_reactor.h"
#include "server/status_conversion.h"
#include "server/terrain_map_service.h"

namespace locus::server {

grpc::ServerWriteReactor<grpc::ByteBuffer>* TerrainMapService::WatchElevationMap(
    grpc::CallbackServerContext* context, const grpc::ByteBuffer* request_bytes) {
  using StatusOnly = internal::StatusOnlyWriteReactor<grpc::ByteBuffer>;
  if (const auth::CallAccess access = AccessOf(context); !access.status().ok()) {
    return new StatusOnly(ToGrpcStatus(access.status()));
  }
  v1::MapRequest request;
  if (absl::Status read =
          internal::ParseStreamRequest("WatchElevationMap", *request_bytes, &request);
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
                                .map_budget = options_.map_budget,
                                .corrections = [this] { return CorrectionsInForce(); }});
}

}  // namespace locus::server
