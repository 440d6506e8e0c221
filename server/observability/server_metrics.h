#ifndef LOCUS_SERVER_OBSERVABILITY_SERVER_METRICS_H_
#define LOCUS_SERVER_OBSERVABILITY_SERVER_METRICS_H_

#include <string>

#include "absl/time/time.h"
#include "server/image_queue.h"
#include "server/map_admission.h"
#include "server/observability/rpc_metrics.h"
#include "server/worker_pool.h"

namespace locus::server::observability {

// What /metrics reads when scraped; none of it is owned.
struct MetricsSources {
  const RpcMetrics* rpcs = nullptr;
  const ImageQueue* image_queue = nullptr;
  const WorkerPool* map_pool = nullptr;
  const WorkerPool* ingest_pool = nullptr;
  // Its refusals and the map pool's are the maps shed.
  const MapAdmission* map_admission = nullptr;
  // The store's directory (rocksdb:DIR), for its size on disk; empty for
  // an in-memory store.
  std::string store_dir;
  absl::Time started;
};

// Every metric of a locus-server in Prometheus's text format: build info and
// uptime, the RPCs (RpcMetrics), the worker pools (threads, busy, queue depth,
// requests shed), the maps shed by reason (the admission's refusals, a full
// map queue: GetStats' maps_shed is their sum), the Table 1 counters (frames acquired, stored,
// refused; maps built, points computed, subimages and the bytes they saved), frames held, the frame
// cache (bytes, budget, hits, misses, hit ratio) and the store's size on disk.
std::string RenderServerMetrics(const MetricsSources& sources);

// Bytes of the regular files under `dir` (recursively); 0 when it cannot be
// read.
uint64_t DirectoryBytes(const std::string& dir);

}  // namespace locus::server::observability

#endif  // LOCUS_SERVER_OBSERVABILITY_SERVER_METRICS_H_
