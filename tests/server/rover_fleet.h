#ifndef LOCUS_TESTS_SERVER_ROVER_FLEET_H_
#define LOCUS_TESTS_SERVER_ROVER_FLEET_H_

// Load for the ingest-fairness test and bench: rovers streaming frames at
// their scanner's rate (StreamFrames, one call per rover, frames due on a
// fixed schedule), and planners asking for maps as fast as they are served.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"

namespace locus::server::testing {

struct RoverFleetOptions {
  int rovers = 4;
  double rate_hz = 2.0;  // the scanner's rate, per rover
  int frames_per_rover = 20;
  int image_size = 256;  // rows = cols of each frame (the Ambler scanner's)
};

struct RoverFleetResult {
  int frames_due = 0;
  int frames_acked_ok = 0;
  // "rover-K frame N: CODE message" of every ack that was not OK, and the
  // calls that did not end OK.
  std::vector<std::string> errors;
  // The most frames of one rover due and not yet acked, looked at as each
  // frame fell due: 1 means every ack came before the next frame was due.
  int max_backlog = 0;
  // From each frame's due time to its ack, ms, every acked frame.
  std::vector<double> ack_latency_ms;
};

// Frames of the test plane (test_frames.h), 256 x 256 by default: rover K
// walks along +x from x = 1000 K (far from the origin, so its frames are not
// in the maps the MapLoad asks for). Built before the run: the frames are
// due at start + i / rate_hz whatever the server does, and each latency
// counts from its due time, so a server that falls behind shows as a
// growing backlog instead of slowing the rovers down.
RoverFleetResult RunRoverFleet(const std::shared_ptr<grpc::Channel>& channel,
                               const RoverFleetOptions& options);

// `callers` threads each asking for `request` (GetElevationMap) again as
// soon as the last one is answered, until Stop(); a refusal that says when
// to come back (RESOURCE_EXHAUSTED with grpc-retry-pushback-ms) is honoured,
// as a well-behaved client would.
class MapLoad {
 public:
  MapLoad(const std::shared_ptr<grpc::Channel>& channel, v1::MapRequest request, int callers);
  ~MapLoad();  // Stop()
  MapLoad(const MapLoad&) = delete;
  MapLoad& operator=(const MapLoad&) = delete;

  void Stop();
  uint64_t served() const { return served_; }
  uint64_t refused() const { return refused_; }
  uint64_t failed() const { return failed_; }  // any other outcome

 private:
  void Run();

  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
  const v1::MapRequest request_;
  std::atomic<bool> stopping_ = false;
  std::atomic<uint64_t> served_ = 0, refused_ = 0, failed_ = 0;
  std::vector<std::thread> threads_;
};

// A request the MapLoad can repeat: a 1 m square 2-3 m ahead of a plane
// frame's body at the origin (kFrontSquareMapRequest) at 1 cm, 10,000
// cells, a few ms of a core.
v1::MapRequest FineFrontSquareMapRequest();

// The nice value of every thread of this process, by its name (/proc).
struct ThreadNice {
  std::string name;
  int nice = 0;
};
std::vector<ThreadNice> ThreadsOfThisProcess();

// The `fraction` quantile (0..1, nearest rank) of `values`; 0 when empty.
double Quantile(std::vector<double> values, double fraction);

}  // namespace locus::server::testing

#endif  // LOCUS_TESTS_SERVER_ROVER_FLEET_H_
