#ifndef LOCUS_CLIENT_MAP_PUSHBACK_H_
#define LOCUS_CLIENT_MAP_PUSHBACK_H_

// When TerrainMapClient::GetElevationMap calls again after a server shed it.
// locus-server refuses a map it cannot start soon (map admission) with
// RESOURCE_EXHAUSTED and the time to come back, as a google.rpc.RetryInfo in
// the status details and as gRPC's grpc-retry-pushback-ms trailer
// (proto::WithRetryDelay). gRPC's own retry policy would honour the trailer
// only for codes it retries, and does not run on an injected channel, so
// the client library waits and calls again itself.

#include <optional>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace locus::client {

// A refusal RESOURCE_EXHAUSTED that says when to come back is tried again
// after that delay, up to max_attempts calls in all and always within the
// call's own deadline: a wait that would end past the deadline, or that is
// longer than max_delay, is not taken, and the refusal is returned as it
// came, with its delay (proto::RetryDelayOf). A RESOURCE_EXHAUSTED without
// a time to come back (a hard limit, a full count queue) is returned at
// once, and so is every other error.
struct MapPushbackRetry {
  // Calls in all, the first included; 1 turns it off.
  int max_attempts = 4;
  // The longest single wait honoured.
  absl::Duration max_delay = absl::Seconds(2);
  // Each wait is the server's delay plus up to this fraction more, drawn at
  // random, so that clients shed together do not all come back at once.
  double jitter = 0.2;
};

// How long to wait before calling again, after `attempts` calls ended with
// `status` and `time_left` remains of the call's deadline; nullopt: return
// `status`. `draw` in [0, 1) picks the jitter.
std::optional<absl::Duration> PushbackWait(const absl::Status& status, int attempts,
                                           absl::Duration time_left, const MapPushbackRetry& policy,
                                           double draw);

// A draw in [0, 1) for PushbackWait, from a generator of the calling thread.
double PushbackDraw();

}  // namespace locus::client

#endif  // LOCUS_CLIENT_MAP_PUSHBACK_H_
