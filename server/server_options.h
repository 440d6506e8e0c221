#ifndef LOCUS_SERVER_SERVER_OPTIONS_H_
#define LOCUS_SERVER_SERVER_OPTIONS_H_

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/locus_solver.h"
#include "core/preprocessed_frame.h"
#include "server/map_budget.h"
#include "storage/retention_policy.h"

namespace locus::server {

// How far ahead of the server's clock a frame's acquired_ns may lie
// (--max_clock_ahead_s): clock skew between the bridge and the server, with
// room to spare. A frame beyond it is refused.
inline constexpr int64_t kDefaultMaxClockAheadS = 60;

// TLS of the listening port, from PEM files (server/auth/listen_security.h).
// No cert_file: plaintext.
struct TlsOptions {
  std::string cert_file;  // --tls_cert: the server's certificate chain
  std::string key_file;   // --tls_key: its private key (unencrypted)
  // --tls_client_ca: mutual TLS; every client must present a certificate
  // this CA signed (any such client has every role unless tokens are
  // required too).
  std::string client_ca_file;
};

// How a locus-server is put together. The defaults are the program's: its
// flags take theirs from here (server/main.cc).
struct ServerOptions {
  // host:port to listen on; port 0 picks a free port (see
  // LocusServer::port()). Empty: no network port, only InProcessChannel().
  // Beyond loopback it needs TLS and tokens or mutual TLS, unless
  // insecure_listen_anywhere (auth::CheckListenSecurity).
  std::string listen_address = "127.0.0.1:50051";
  TlsOptions tls;
  // Serve a non-loopback listen_address without TLS or peer authentication.
  bool insecure_listen_anywhere = false;
  // Bearer tokens and their roles (server/auth/token_table.h), reread by
  // LocusServer::ReloadTokens. Empty: no token is asked for, every caller
  // may do everything.
  std::string token_file;
  // Frame store: "memory", "rocksdb:DIR" or "postgres:URI" (storage::OpenFrameStore).
  std::string store_spec = "rocksdb:./locus-store";
  // What the store keeps (--retain_mb, --retain_frames, --retain_hours);
  // unlimited by default.
  storage::RetentionPolicy retention;
  // A frame acquired more than this many seconds after the server's clock
  // says it is now is refused (INVALID_ARGUMENT naming frame.acquired_ns):
  // one bridge clock glitch must not make every stored frame look old to
  // retention. In [1, 315360000] (ten years).
  int64_t max_clock_ahead_s = kDefaultMaxClockAheadS;
  // RAM budget for decoded frames (--cache_mb); the metadata of every
  // stored frame is kept besides.
  std::size_t cache_bytes = std::size_t{256} << 20;
  // What one map may hold and examine (--map_frame_budget_mb sets its
  // frame_bytes): decoded frames take at most cache_bytes plus
  // map_workers x map_budget.frame_bytes.
  MapBudget map_budget;
  // Map computation threads; 0: the machine's hardware threads, at least 2.
  int map_workers = 0;
  // How much lower than the rest of the server the map threads run (Linux
  // nice, per thread; 0 to 19): a runnable ingest thread takes a core from
  // a map thread, so frames are stored and acked at the scanner's rate under
  // any map load (server/README.md, "Sharing the cores"). At 19 a busy map
  // thread keeps about 1.5% of a core an ingest thread wants (scheduler
  // weights 15 : 1024); 0 shares the cores evenly (as before).
  int map_nice = 19;
  // Map requests are admitted by the work they queue (MapAdmission): while
  // the estimated wait of the work ahead stays within max_map_queue_ms. The
  // count of requests waiting for a thread is capped besides, at
  // map_queue_capacity. Beyond either, RESOURCE_EXHAUSTED.
  int max_map_queue_ms = 250;
  int map_queue_capacity = 1024;
  // Threads that preprocess and store incoming frames (two overlap one
  // frame's preprocessing with another's synced write), and the frames that
  // may wait for them; beyond this a frame is acked RESOURCE_EXHAUSTED.
  int ingest_workers = 2;
  int ingest_queue_capacity = 64;
  // A StreamFrames call reads on only while fewer of its frames are unacked.
  int max_frames_in_flight_per_stream = 4;
  // WatchElevationMap: least time between two maps of one watch (from the
  // start of one build to the start of the next), and the most watches open
  // at once (beyond: RESOURCE_EXHAUSTED).
  int watch_min_interval_ms = 200;
  int max_watches = 64;
  // HOST:PORT of the HTTP port serving /metrics (Prometheus text format);
  // port 0 picks a free one (LocusServer::metrics_port()). Empty: none.
  std::string metrics_listen;
  // Largest gRPC message either way (a 256 x 256 frame is ~256 KiB, a
  // 1000 x 1000 map ~13 MiB).
  int max_message_bytes = 64 * 1024 * 1024;
  // Seconds calls in progress may take to finish on shutdown (SIGTERM)
  // before they are cancelled.
  double shutdown_grace_s = 5.0;
  core::PreprocessOptions preprocess;
  core::LocusSolverOptions solver;
};

}  // namespace locus::server

#endif  // LOCUS_SERVER_SERVER_OPTIONS_H_
