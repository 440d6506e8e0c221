// The service's state and shutdown; each RPC's handler is in
// server/handlers/<method>.cc.
#include "server/terrain_map_service.h"

#include <optional>

#include "absl/strings/str_cat.h"
#include "proto/status_details.h"

namespace locus::server {

TerrainMapService::TerrainMapService(ImageQueue* image_queue, WorkerPool* ingest_pool,
                                     WorkerPool* map_pool, const TerrainMapServiceOptions& options)
    : image_queue_(image_queue),
      ingest_pool_(ingest_pool),
      map_pool_(map_pool),
      options_(options),
      map_admission_(map_pool->threads(), options.max_map_queue_delay),
      watches_(options.max_watches) {}

internal::ElevationCorrections TerrainMapService::CorrectionsInForce() const {
  if (options_.compensation == nullptr) return {};
  return options_.compensation->CorrectionsInForce();
}

auth::CallAccess TerrainMapService::AccessOf(const grpc::CallbackServerContext* context) const {
  return options_.authorizer == nullptr ? auth::CallAccess()
                                        : options_.authorizer->AccessOf(context);
}

absl::Status TerrainMapService::SheddingRefusal(grpc::CallbackServerContext* context,
                                                absl::Status refusal) {
  if (const std::optional<absl::Duration> delay = proto::RetryDelayOf(refusal)) {
    context->AddTrailingMetadata(proto::kRetryPushbackMetadataKey,
                                 absl::StrCat(absl::ToInt64Milliseconds(*delay)));
  }
  return refusal;
}

void TerrainMapService::StartDraining() {
  work_.StartDraining();
  // Open watches are accepted work too: each ends (UNAVAILABLE) once its map
  // in progress is done, so AwaitIdle does not wait out the grace for them.
  watches_.DrainAll();
}

bool TerrainMapService::AwaitIdle(absl::Duration timeout) { return work_.AwaitIdle(timeout); }

}  // namespace locus::server
