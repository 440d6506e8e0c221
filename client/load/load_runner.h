#ifndef LOCUS_CLIENT_LOAD_LOAD_RUNNER_H_
#define LOCUS_CLIENT_LOAD_LOAD_RUNNER_H_

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "client/load/latency_recorder.h"
#include "client/load/map_request_mix.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"

namespace locus::load {

// How a load run drives the server.
struct LoadOptions {
  // Requests in flight at most.
  int concurrency = 1;
  // The measured part ends after `requests` requests, or (requests == 0)
  // once `duration` has passed.
  uint64_t requests = 0;
  absl::Duration duration = absl::ZeroDuration();
  // 0: closed loop (each of `concurrency` callers sends its next request when
  // its last one completes). > 0: open loop at this many requests a second;
  // a request's latency counts from when it was due, so a server that falls
  // behind shows its queueing (no coordinated omission), and when
  // `concurrency` requests are in flight the next waits, its clock running.
  double rate_per_s = 0.0;
  // Requests started in the first `warmup` are sent but not measured.
  absl::Duration warmup = absl::ZeroDuration();
  absl::Duration deadline = absl::Seconds(10);
  // > 0: the measured requests are also counted in windows of this length,
  // by when each was due (so a soak shows whether p99 drifts); 0: not.
  absl::Duration interval = absl::ZeroDuration();
};

// INVALID_ARGUMENT naming the flag (--concurrency, --requests/--duration_s,
// --rate, --warmup_s, --deadline_s, --interval_s) for options that cannot
// run.
absl::Status ValidateLoadOptions(const LoadOptions& options);

struct LoadResult {
  LatencyRecorder latencies;  // the measured requests
  // With options.interval: entry k holds the measured requests due in
  // [k, k + 1) intervals after the measured part began.
  std::vector<LatencyRecorder> by_interval;
  absl::Duration interval = absl::ZeroDuration();
  // From the start of the measured part to its last completion.
  absl::Duration elapsed = absl::ZeroDuration();
  uint64_t warmup_requests = 0;
};

// Runs GetElevationMap requests from `mix` against `stub` on gRPC's callback
// API until the options' bound; returns once every request has completed.
LoadResult RunLoad(v1::TerrainMapService::Stub& stub, MapRequestMix& mix,
                   const LoadOptions& options);

}  // namespace locus::load

#endif  // LOCUS_CLIENT_LOAD_LOAD_RUNNER_H_
