#ifndef LOCUS_CLIENT_TERRAIN_MAP_CLIENT_H_
#define LOCUS_CLIENT_TERRAIN_MAP_CLIENT_H_

// A blocking C++ client of locus.v1.TerrainMapService that speaks core
// types. Thread-safe: one client (and its channel) can serve many threads.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/client_credentials.h"
#include "client/elevation_map_reply.h"
#include "client/elevation_map_watch.h"
#include "client/map_pushback.h"
#include "core/elevation_map.h"
#include "core/subimage.h"
#include "grpcpp/channel.h"
#include "locus/v1/elevation_map.pb.h"
#include "locus/v1/terrain_map_service.grpc.pb.h"
#include "locus/v1/terrain_map_service.pb.h"
#include "proto/keepalive_policy.h"

namespace locus::client {

// gRPC's default receive limit is 4 MiB, far below a large map or frame.
// Receive: the solver's cap of 16 M cells at 13 bytes per cell is 208 MB.
inline constexpr int kDefaultMaxReceiveMessageBytes = 256 * 1024 * 1024;
// Send: the largest frame (4096 x 4096 pixels, two uint16 layers) is 64 MiB
// plus its tags.
inline constexpr int kDefaultMaxSendMessageBytes = 128 * 1024 * 1024;

struct ClientOptions {
  int max_receive_message_bytes = kDefaultMaxReceiveMessageBytes;
  int max_send_message_bytes = kDefaultMaxSendMessageBytes;
  // Deadline of the unary calls that take none as an argument (GetStats).
  absl::Duration default_deadline = absl::Seconds(10);
  // Reconnection backoff of a Connect()ed channel: a robot's server that
  // restarts is found again within about max_reconnect_backoff.
  absl::Duration initial_reconnect_backoff = absl::Milliseconds(200);
  absl::Duration max_reconnect_backoff = absl::Seconds(2);
  // TLS and the bearer token of a Connect()ed channel; plaintext and no
  // token by default.
  ClientSecurity security;
  // A Connect()ed channel retries the reads (GetElevationMap, GetSubimages,
  // GetStats, GetCompensation, GetCalibration: idempotent) that fail
  // UNAVAILABLE, up to 4 attempts 0.1-1 s apart within their deadline,
  // through gRPC's retry policy (kReadRetryServiceConfig), so a server
  // restarting or a link dropping for a moment is ridden out.
  bool retry_reads = true;
  // GetElevationMap comes back when a shedding server says to
  // (client/map_pushback.h).
  // locus-load does not use it: its requests measure the shedding itself.
  MapPushbackRetry map_pushback;
  // Unary calls wait for the channel to connect (up to their deadline)
  // instead of failing UNAVAILABLE at once while it is down.
  bool wait_for_ready = false;
  // While a call is open (a watch, a frame upload, a subimage stream), the
  // channel pings the server after this long without data and gives up the
  // connection, failing the call UNAVAILABLE, when no answer comes within
  // keepalive_timeout: a link that drops silently is noticed instead of a
  // watch waiting forever. At least locus-server's 5 s between pings;
  // infinite turns keepalive off.
  absl::Duration keepalive_time = absl::Seconds(30);
  absl::Duration keepalive_timeout = absl::Seconds(10);
};

// The least ClientOptions::keepalive_time Connect accepts: the interval
// between pings locus-server allows.
inline constexpr absl::Duration kMinKeepaliveTime =
    absl::Milliseconds(proto::kMinClientPingIntervalMs);

// The service config a Connect()ed channel with retry_reads uses.
extern const char kReadRetryServiceConfig[];

class TerrainMapClient {
 public:
  // Uses `channel` as given (e.g. grpc::Server::InProcessChannel in tests);
  // message size limits are the channel's. `channel` must not be null.
  explicit TerrainMapClient(std::shared_ptr<grpc::Channel> channel, ClientOptions options = {});

  // Creates a channel to `address` ("host:port", "unix:/path") with the
  // options' message size limits, TLS when options.security has a CA, and
  // its bearer token on every call. Does not wait for the server: call
  // WaitForReady. INVALID_ARGUMENT naming `address` when it is empty, the
  // limits are not positive, or the security options are inconsistent
  // (CheckClientSecurity). A server that refuses the TLS handshake shows as
  // UNAVAILABLE on the calls.
  static absl::StatusOr<std::unique_ptr<TerrainMapClient>> Connect(
      std::string address, const ClientOptions& options = {});

  TerrainMapClient(const TerrainMapClient&) = delete;
  TerrainMapClient& operator=(const TerrainMapClient&) = delete;

  // Waits up to `timeout` for the server to answer (a GetStats call with
  // wait_for_ready, so it works on in-process channels too). OK once it
  // answers, DEADLINE_EXCEEDED naming the target when it does not.
  absl::Status WaitForReady(absl::Duration timeout);

  // Builds an elevation map. `deadline` bounds the whole call (solver time,
  // transfer and any waits for a shedding server, options.map_pushback).
  // Returns the server's status on failure (INVALID_ARGUMENT naming the
  // request field, FAILED_PRECONDITION, RESOURCE_EXHAUSTED, with its time to
  // come back when the server gave one, DEADLINE_EXCEEDED, UNAVAILABLE,
  // ...), with "GetElevationMap: " prefixed to the message; INTERNAL when
  // the reply does not decode.
  absl::StatusOr<ElevationMapReply> GetElevationMap(const v1::MapRequest& request,
                                                    absl::Duration deadline);

  // Subscribes to the map of `request`: the current map at once when the
  // server holds a frame of the source (otherwise once the first frame that
  // sees the region is stored), then a fresh map whenever a newly stored
  // frame can see the region. The call has no deadline; end it with
  // Cancel() or by destroying the watch. Errors (INVALID_ARGUMENT naming the
  // request field, RESOURCE_EXHAUSTED beyond the server's --max_watches,
  // UNAVAILABLE) come from the watch's WaitUntilSubscribed and Next.
  std::unique_ptr<ElevationMapWatch> WatchElevationMap(const v1::MapRequest& request);

  // The Image Queue Manager's subimage query: for each stored frame that
  // sees the world-frame prism request.polygon_world x request.band, newest
  // first, the rectangle of its image that does, with its ranges, edges and
  // geometry. `deadline` bounds the whole stream. The server's status on
  // failure (INVALID_ARGUMENT naming polygon_world or band, ...), with
  // "GetSubimages: " prefixed; INTERNAL when a subimage does not decode.
  absl::StatusOr<std::vector<core::Subimage>> GetSubimages(const v1::SubimageRequest& request,
                                                           absl::Duration deadline);

  // The server's counters (the paper's Table 1).
  absl::StatusOr<v1::Stats> GetStats();
  absl::StatusOr<v1::Stats> GetStats(absl::Duration deadline);

  // Closed-loop elevation compensation (proto/locus/v1/terrain_map_service.proto):
  // the feet of one step, the source's controller, its configuration
  // (admin). The server's status on failure, with the method prefixed.
  absl::StatusOr<v1::ReportFootContactsResponse> ReportFootContacts(
      const v1::ReportFootContactsRequest& request);
  absl::StatusOr<v1::Compensation> GetCompensation(const v1::CompensationRequest& request);
  absl::StatusOr<v1::Compensation> ConfigureCompensation(
      const v1::ConfigureCompensationRequest& request);
  // Scanner-to-body calibration: the source's, and setting it (admin).
  absl::StatusOr<v1::Calibration> GetCalibration(const v1::CalibrationRequest& request);
  absl::StatusOr<v1::Calibration> SetCalibration(const v1::SetCalibrationRequest& request);

  // The channel and stub, for calls this class does not wrap (e.g.
  // StreamFrames, see FrameUploader).
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  v1::TerrainMapService::Stub& stub() { return *stub_; }
  const ClientOptions& options() const { return options_; }
  // The address given to Connect, or "(channel)" for an injected channel.
  const std::string& target() const { return target_; }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::string target_ = "(channel)";
  std::unique_ptr<v1::TerrainMapService::Stub> stub_;
  ClientOptions options_;
};

}  // namespace locus::client

#endif  // LOCUS_CLIENT_TERRAIN_MAP_CLIENT_H_
