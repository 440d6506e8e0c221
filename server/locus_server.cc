#include "server/locus_server.h"

#include <chrono>
#include <cstring>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "grpc/health/v1/health.pb.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "program/logging.h"
#include "program/phase_log.h"
#include "proto/keepalive_policy.h"
#include "server/auth/auth_interceptor.h"
#include "server/auth/listen_security.h"
#include "server/observability/call_observer.h"
#include "server/observability/server_metrics.h"

namespace locus::server {
namespace {

// How often health asks whether the store can write.
constexpr absl::Duration kStoreHealthInterval = absl::Milliseconds(100);
// Ten years.
constexpr int64_t kMaxClockAheadS = int64_t{10} * 365 * 24 * 3600;

absl::Status ValidateOptions(const ServerOptions& options) {
  if (options.map_workers < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--map_workers: must be >= 0 (0 = one per core), got ", options.map_workers));
  }
  if (options.map_nice < 0 || options.map_nice > kMaxWorkerNice) {
    return absl::InvalidArgumentError(
        absl::StrCat("--map_nice: must be in [0, ", kMaxWorkerNice, "], got ", options.map_nice));
  }
  if (options.max_map_queue_ms < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max_map_queue_ms: must be >= 1, got ", options.max_map_queue_ms));
  }
  if (options.map_queue_capacity < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--map_queue: must be >= 1, got ", options.map_queue_capacity));
  }
  if (options.ingest_workers < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--ingest_workers: must be >= 1, got ", options.ingest_workers));
  }
  if (options.ingest_queue_capacity < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--ingest_queue: must be >= 1, got ", options.ingest_queue_capacity));
  }
  if (options.max_frames_in_flight_per_stream < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_frames_in_flight_per_stream: must be >= 1, got ",
                     options.max_frames_in_flight_per_stream));
  }
  if (options.watch_min_interval_ms < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--watch_min_interval_ms: must be >= 0, got ", options.watch_min_interval_ms));
  }
  if (options.max_watches < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max_watches: must be >= 1, got ", options.max_watches));
  }
  if (options.max_clock_ahead_s < 1 || options.max_clock_ahead_s > kMaxClockAheadS) {
    return absl::InvalidArgumentError(absl::StrCat("--max_clock_ahead_s: must be in [1, ",
                                                   kMaxClockAheadS, "], got ",
                                                   options.max_clock_ahead_s));
  }
  if (options.map_budget.frame_bytes == 0) {
    return absl::InvalidArgumentError("--map_frame_budget_mb: must be >= 1");
  }
  if (options.map_budget.max_frames < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("map_budget.max_frames: must be >= 1, got ", options.map_budget.max_frames));
  }
  if (options.max_message_bytes < 4 * 1024 * 1024) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_message_bytes: must be >= 4 MiB, got ", options.max_message_bytes));
  }
  if (!options.listen_address.empty() && options.listen_address.find(':') == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--listen: expected HOST:PORT (e.g. 127.0.0.1:50051), got '", options.listen_address, "'"));
  }
  return auth::CheckListenSecurity(options);
}

}  // namespace

std::string AddressWithPort(const std::string& listen_address, int port) {
  const std::size_t colon = listen_address.rfind(':');
  const std::string host =
      colon == std::string::npos ? listen_address : listen_address.substr(0, colon);
  return absl::StrCat(host, ":", port);
}

absl::StatusOr<std::unique_ptr<LocusServer>> LocusServer::Start(const ServerOptions& options) {
  LOCUS_RETURN_IF_ERROR(ValidateOptions(options));
  storage::FrameStoreOptions store_options;
  store_options.retention = options.retention;
  absl::StatusOr<std::unique_ptr<storage::FrameStore>> store;
  {
    program::PhaseLog phase("store_open");
    store = storage::OpenFrameStore(options.store_spec, store_options);
  }
  LOCUS_RETURN_IF_ERROR(store.status());
  LOCUS_ASSIGN_OR_RETURN(std::unique_ptr<storage::SourceStateStore> source_state_store,
                         storage::OpenSourceStateStore(options.store_spec));
  return Start(options, *std::move(store), std::move(source_state_store));
}

absl::StatusOr<std::unique_ptr<LocusServer>> LocusServer::Start(
    const ServerOptions& options, std::unique_ptr<storage::FrameStore> store,
    std::unique_ptr<storage::SourceStateStore> source_state_store) {
  LOCUS_RETURN_IF_ERROR(ValidateOptions(options));
  std::unique_ptr<LocusServer> server(new LocusServer(options));
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (!options.tls.cert_file.empty()) {
    LOCUS_ASSIGN_OR_RETURN(server->tls_identity_, auth::TlsIdentity::Create(options.tls));
    credentials = server->tls_identity_->credentials();
  }
  if (!options.token_file.empty()) {
    LOCUS_ASSIGN_OR_RETURN(server->authorizer_, auth::CallAuthorizer::Create(options.token_file));
  }
  {
    // Lists every stored frame's metadata and indexes its footprint.
    program::PhaseLog phase("frames_list");
    LOCUS_ASSIGN_OR_RETURN(
        server->image_queue_,
        ImageQueue::Create(std::move(store), options.preprocess, options.cache_bytes,
                           options.max_clock_ahead_s * 1'000'000'000));
  }
  server->source_state_ = source_state_store != nullptr ? std::move(source_state_store)
                                                        : storage::NewMemorySourceStateStore();
  LOCUS_ASSIGN_OR_RETURN(server->compensation_,
                         CompensationRegistry::Open(server->source_state_.get()));
  LOCUS_ASSIGN_OR_RETURN(server->calibration_,
                         CalibrationRegistry::Open(server->source_state_.get()));
  server->source_state_sync_ = std::make_unique<SourceStateSync>(
      server->image_queue_.get(), server->compensation_.get(), server->calibration_.get());
  server->ingest_pool_ =
      std::make_unique<WorkerPool>("ingest", options.ingest_workers, options.ingest_queue_capacity);
  // Maps run niced, ingest not: frames keep up with the scanners under any
  // map load.
  server->map_pool_ = std::make_unique<WorkerPool>("map", ResolveWorkerThreads(options.map_workers),
                                                   options.map_queue_capacity, options.map_nice);
  server->service_ = std::make_unique<TerrainMapService>(
      server->image_queue_.get(), server->ingest_pool_.get(), server->map_pool_.get(),
      TerrainMapServiceOptions{
          .max_frames_in_flight_per_stream = options.max_frames_in_flight_per_stream,
          .solver = options.solver,
          .map_budget = options.map_budget,
          .watch_min_interval = absl::Milliseconds(options.watch_min_interval_ms),
          .max_watches = options.max_watches,
          .max_reply_bytes = options.max_message_bytes,
          .max_map_queue_delay = absl::Milliseconds(options.max_map_queue_ms),
          .authorizer = server->authorizer_.get(),
          .compensation = server->compensation_.get(),
          .calibration = server->calibration_.get(),
      });

  // Reflection finds services in protobuf's generated pool; naming the health
  // messages links their file (and the Health service) into it.
  grpc::health::v1::HealthCheckRequest::descriptor();
  // Both are process-wide switches read when a builder is created.
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  grpc::ServerBuilder builder;
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  builder.RegisterService(server->service_.get());
  // gRPC sets SO_REUSEPORT by default: a second server on a port in use
  // would start and take part of its connections instead of failing.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             proto::kMinClientPingIntervalMs);
  {
    // The observer first, so that it sees the calls auth refuses too.
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> factories;
    factories.push_back(observability::NewCallObserverFactory(server->rpc_metrics_.get()));
    if (server->authorizer_ != nullptr) {
      factories.push_back(auth::NewAuthInterceptorFactory(server->authorizer_.get()));
    }
    builder.experimental().SetInterceptorCreators(std::move(factories));
  }
  int selected_port = 0;
  if (!options.listen_address.empty()) {
    builder.AddListeningPort(options.listen_address, credentials, &selected_port);
  }
  server->grpc_server_ = builder.BuildAndStart();
  if (server->grpc_server_ == nullptr || (!options.listen_address.empty() && selected_port == 0)) {
    return absl::UnavailableError(absl::StrCat("--listen: cannot listen on '",
                                               options.listen_address,
                                               "' (address in use or not local?)"));
  }
  server->port_ = selected_port;
  if (!options.listen_address.empty()) {
    server->address_ = AddressWithPort(options.listen_address, selected_port);
  }
  server->started_ = absl::Now();
  if (!options.metrics_listen.empty()) {
    observability::MetricsSources sources{
        .rpcs = server->rpc_metrics_.get(),
        .image_queue = server->image_queue_.get(),
        .map_pool = server->map_pool_.get(),
        .ingest_pool = server->ingest_pool_.get(),
        .map_admission = &server->service_->map_admission(),
        .store_dir = absl::StartsWith(options.store_spec, "rocksdb:")
                         ? options.store_spec.substr(std::strlen("rocksdb:"))
                         : "",
        .started = server->started_};
    LOCUS_ASSIGN_OR_RETURN(
        server->metrics_http_,
        observability::MetricsHttpServer::Start(options.metrics_listen, [sources] {
          return observability::RenderServerMetrics(sources);
        }));
  }
  grpc::HealthCheckServiceInterface* health = server->grpc_server_->GetHealthCheckService();
  if (health != nullptr) {
    health->SetServingStatus(v1::TerrainMapService::service_full_name(), true);
    ImageQueue* queue = server->image_queue_.get();
    server->store_health_ = std::make_unique<StoreHealthWatcher>(
        [queue] { return queue->CheckStoreWritable(); },
        [health](const absl::Status& writable) {
          if (writable.ok()) {
            program::Log(program::LogLevel::kInfo, "store_writable",
                         {{"message", "the store writes again: SERVING"}});
          } else {
            program::Log(program::LogLevel::kError, "store_not_writable",
                         {{"message", "the store cannot write: NOT_SERVING until it can"},
                          {"code", absl::StatusCodeToString(writable.code())},
                          {"reason", writable.message()}});
          }
          health->SetServingStatus(writable.ok());
        },
        kStoreHealthInterval);
  }
  return server;
}

LocusServer::~LocusServer() { Shutdown(absl::ZeroDuration()); }

std::shared_ptr<grpc::Channel> LocusServer::InProcessChannel() const {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options_.max_message_bytes);
  args.SetMaxSendMessageSize(options_.max_message_bytes);
  return grpc_server_->InProcessChannel(args);
}

void LocusServer::Shutdown(absl::Duration grace) {
  {
    absl::MutexLock lock(&shutdown_mutex_);
    if (shutdown_started_) {
      shutdown_mutex_.Await(absl::Condition(&shut_down_));
      return;
    }
    shutdown_started_ = true;
  }
  metrics_http_.reset();
  if (grpc_server_ != nullptr) {
    // Stopped first, so that it cannot turn health back to SERVING.
    if (store_health_ != nullptr) store_health_->Stop();
    grpc::HealthCheckServiceInterface* health = grpc_server_->GetHealthCheckService();
    if (health != nullptr) health->SetServingStatus(false);
    // Let accepted work finish (maps answered, frames stored and acked) for
    // up to `grace`, refusing new work meanwhile...
    service_->StartDraining();
    service_->AwaitIdle(grace);
    // ...then stop at once: what is left is idle (a stream waiting for
    // frames, an open connection), or over its grace. gRPC would otherwise
    // wait out the deadline for every connected client to go away. Shutdown
    // still waits for calls whose work is running (a map being computed)
    // to finish; the pools keep running until then.
    grpc_server_->Shutdown(std::chrono::system_clock::now());
  }
  if (map_pool_ != nullptr) map_pool_->Shutdown();
  if (ingest_pool_ != nullptr) ingest_pool_->Shutdown();
  absl::MutexLock lock(&shutdown_mutex_);
  shut_down_ = true;
}

absl::StatusOr<std::size_t> LocusServer::ReloadTokens() {
  if (authorizer_ == nullptr) {
    return absl::FailedPreconditionError("no --token_file: there are no tokens to reload");
  }
  return authorizer_->Reload();
}

absl::Status LocusServer::ReloadTls() {
  if (tls_identity_ == nullptr) {
    return absl::FailedPreconditionError("no --tls_cert: there are no certificates to reload");
  }
  return tls_identity_->Reload();
}

void LocusServer::Wait() {
  absl::MutexLock lock(&shutdown_mutex_);
  shutdown_mutex_.Await(absl::Condition(&shut_down_));
}

}  // namespace locus::server
