#ifndef LOCUS_CLIENT_ELEVATION_MAP_WATCH_H_
#define LOCUS_CLIENT_ELEVATION_MAP_WATCH_H_

// One WatchElevationMap subscription: the server sends a fresh map whenever
// a newly stored frame can see the region (at most one per the server's
// --watch_min_interval_ms; frames arriving meanwhile coalesce into the next
// map). Made by TerrainMapClient::WatchElevationMap.

#include <future>
#include <memory>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/elevation_map_reply.h"
#include "locus/v1/elevation_map.pb.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"

namespace locus::client {

// Thread-safe. The client holds at most one received map that Next has not
// taken, and reads the next only once it is taken: a slow reader pushes back
// on the server (flow control), which then sends the newest map instead of
// queueing old ones.
class ElevationMapWatch {
 public:
  // Cancels the watch and waits for the call to end.
  ~ElevationMapWatch();
  ElevationMapWatch(const ElevationMapWatch&) = delete;
  ElevationMapWatch& operator=(const ElevationMapWatch&) = delete;

  // Waits up to `timeout` for the server to accept the watch (its initial
  // metadata, sent before any map). OK once accepted; the call's status
  // when it ended instead (INVALID_ARGUMENT naming the request field,
  // RESOURCE_EXHAUSTED at the server's cap on watches, UNAVAILABLE, ...);
  // DEADLINE_EXCEEDED when neither happened in time.
  absl::Status WaitUntilSubscribed(absl::Duration timeout);

  // The next map, waiting up to `timeout` (absl::InfiniteDuration(): as long
  // as it takes). DEADLINE_EXCEEDED when none came in time (the watch goes
  // on). Once the call has ended, its status with "WatchElevationMap: "
  // prefixed: CANCELLED after Cancel, UNAVAILABLE when the server shuts down
  // or is unreachable, INVALID_ARGUMENT naming the request field, ...;
  // INTERNAL when a map does not decode.
  absl::StatusOr<ElevationMapReply> Next(absl::Duration timeout);

  // Ends the watch; Next then returns CANCELLED (a map already received is
  // dropped). Any thread, any number of times.
  void Cancel();

 private:
  friend class TerrainMapClient;
  struct State;
  class Reactor;

  ElevationMapWatch(std::shared_ptr<State> state, Reactor* reactor,
                    std::future<void> reactor_finished)
      : state_(std::move(state)),
        reactor_(reactor),
        reactor_finished_(std::move(reactor_finished)) {}
  static std::unique_ptr<ElevationMapWatch> Start(v1::TerrainMapService::Stub& stub,
                                                  const v1::MapRequest& request);

  std::shared_ptr<State> state_;
  Reactor* const reactor_;              // deletes itself once the call is done
  std::future<void> reactor_finished_;  // ready once the reactor is gone
};

}  // namespace locus::client

#endif  // LOCUS_CLIENT_ELEVATION_MAP_WATCH_H_
