#ifndef LOCUS_SERVER_LOCUS_SERVER_H_
#define LOCUS_SERVER_LOCUS_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "grpcpp/grpcpp.h"
#include "server/auth/call_authorizer.h"
#include "server/auth/tls_identity.h"
#include "server/calibration_service.h"
#include "server/compensation_service.h"
#include "server/image_queue.h"
#include "server/observability/metrics_http_server.h"
#include "server/observability/rpc_metrics.h"
#include "server/server_options.h"
#include "server/source_state_sync.h"
#include "server/store_health.h"
#include "server/terrain_map_service.h"
#include "server/worker_pool.h"
#include "storage/frame_store.h"
#include "storage/source_state_store.h"

namespace locus::server {

// A running locus-server: the frame store, the Image Queue Manager, the
// worker pools, the TerrainMapService, the health service and server
// reflection, in one grpc::Server. Health answers SERVING while the store
// can write and NOT_SERVING while it cannot (a full disk: checked every
// 100 ms, so it turns SERVING again within about that once space is back)
// and from shutdown on. Use it in-process from tests and
// benchmarks:
//
//   ServerOptions options;
//   options.listen_address = "127.0.0.1:0";  // or "" for in-process only
//   options.store_spec = "memory";
//   auto server = LocusServer::Start(options).value();
//   auto stub = locus::v1::TerrainMapService::NewStub(server->InProcessChannel());
//   // or grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials())
//
// With options.token_file every call but health and reflection needs a
// bearer token with the method's role (server/auth/); with options.tls the
// port speaks TLS.
//
// Destroying it shuts it down.
class LocusServer {
 public:
  // Opens options.store_spec, loads and preprocesses the stored frames, and
  // starts serving. INVALID_ARGUMENT naming the option (`--store`,
  // `--listen`, `--tls_cert`, `--token_file`, ...) for a bad option or
  // file, and for a non-loopback --listen without TLS and authentication
  // (auth::CheckListenSecurity); UNAVAILABLE when the address cannot
  // be bound; the store's status when it cannot be opened or listed.
  static absl::StatusOr<std::unique_ptr<LocusServer>> Start(const ServerOptions& options);
  // As above with a store the caller opened (options.store_spec is unused)
  // and, unless given, the sources' controllers and calibrations in memory.
  static absl::StatusOr<std::unique_ptr<LocusServer>> Start(
      const ServerOptions& options, std::unique_ptr<storage::FrameStore> store,
      std::unique_ptr<storage::SourceStateStore> source_state_store = nullptr);

  ~LocusServer();
  LocusServer(const LocusServer&) = delete;
  LocusServer& operator=(const LocusServer&) = delete;

  // The port selected when listening (the real one when asked for port 0);
  // 0 when not listening.
  int port() const { return port_; }
  // host:port actually listened on ("127.0.0.1:41234"); empty when not
  // listening.
  const std::string& address() const { return address_; }

  // A channel to this server without a network, with the server's maximum
  // message size on the client side too.
  std::shared_ptr<grpc::Channel> InProcessChannel() const;

  // Health turns NOT_SERVING and new map requests and frames are refused
  // (UNAVAILABLE) while the work already accepted finishes, for up to
  // `grace`; then every remaining call is cancelled (idle streams and
  // connections do not hold shutdown up), and the worker pools drain and
  // stop. Idempotent and thread-safe.
  void Shutdown(absl::Duration grace = absl::Seconds(5));

  // Blocks until Shutdown() has completed (from another thread).
  void Wait();

  // Rereads options.token_file (on SIGHUP): the number of tokens now
  // accepted. A file that cannot be read or parsed keeps the tokens as they
  // were, and the status says why; FAILED_PRECONDITION without a token file.
  absl::StatusOr<std::size_t> ReloadTokens();
  // Rereads options.tls's files (on SIGHUP): when they pass the start-up
  // checks, new connections get them within a second
  // (auth::TlsIdentity); otherwise the files before stay served, and the
  // status says why naming the flag. FAILED_PRECONDITION without TLS.
  absl::Status ReloadTls();

  // The port serving /metrics; 0 without options.metrics_listen.
  int metrics_port() const { return metrics_http_ == nullptr ? 0 : metrics_http_->port(); }
  // When Start returned.
  absl::Time started() const { return started_; }
  // Every call's count, duration and status (the call observer's).
  const observability::RpcMetrics& rpc_metrics() const { return *rpc_metrics_; }

  const ServerOptions& options() const { return options_; }
  ImageQueue& image_queue() { return *image_queue_; }
  WorkerPool& map_pool() { return *map_pool_; }
  WorkerPool& ingest_pool() { return *ingest_pool_; }
  TerrainMapService& service() { return *service_; }
  grpc::Server& grpc_server() { return *grpc_server_; }

 private:
  explicit LocusServer(const ServerOptions& options) : options_(options) {}

  const ServerOptions options_;
  absl::Time started_;
  // Outlives grpc_server_, whose call observer counts into it.
  std::unique_ptr<observability::RpcMetrics> rpc_metrics_ =
      std::make_unique<observability::RpcMetrics>();
  // Null without a token file. Outlives grpc_server_, whose interceptors
  // point to it.
  std::unique_ptr<auth::CallAuthorizer> authorizer_;
  // Null without TLS. Outlives grpc_server_, which reads its files.
  std::unique_ptr<auth::TlsIdentity> tls_identity_;
  std::unique_ptr<ImageQueue> image_queue_;
  // Each source's compensation controller and calibration; the registries
  // use the store.
  std::unique_ptr<storage::SourceStateStore> source_state_;
  std::unique_ptr<CompensationRegistry> compensation_;
  std::unique_ptr<CalibrationRegistry> calibration_;
  // What other replicas change of them, re-read; goes before them.
  std::unique_ptr<SourceStateSync> source_state_sync_;
  std::unique_ptr<WorkerPool> ingest_pool_;
  std::unique_ptr<WorkerPool> map_pool_;
  std::unique_ptr<TerrainMapService> service_;
  std::unique_ptr<grpc::Server> grpc_server_;
  std::unique_ptr<StoreHealthWatcher> store_health_;
  // Stopped before the rest goes: a scrape reads the queue and the pools.
  std::unique_ptr<observability::MetricsHttpServer> metrics_http_;
  int port_ = 0;
  std::string address_;

  absl::Mutex shutdown_mutex_;
  bool shutdown_started_ ABSL_GUARDED_BY(shutdown_mutex_) = false;
  bool shut_down_ ABSL_GUARDED_BY(shutdown_mutex_) = false;
};

// The host part of "host:port" or "[v6]:port" with `port` put in its place.
std::string AddressWithPort(const std::string& listen_address, int port);

}  // namespace locus::server

#endif  // LOCUS_SERVER_LOCUS_SERVER_H_
