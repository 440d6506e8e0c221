// locus-server: the Locus terrain map server (locus.v1.TerrainMapService).
//
//   locus-server --listen 127.0.0.1:50051 --store rocksdb:./locus-store
//
// Prints "locus-server listening on HOST:PORT" once serving; --port_file
// receives the selected port (useful with --listen HOST:0). SIGINT or
// SIGTERM shut it down cleanly; SIGHUP rereads --token_file and the TLS files.
//
//   locus-server --hash_token < token.txt
//
// prints the hash field of a token file line for the token read from
// stdin (server/README.md) and exits.
//
// Exit codes: 0 after a clean shutdown, 2 for bad flags (a non-loopback
// --listen without TLS and authentication among them), 1 when the server cannot start (e.g. a store
// whose write-ahead log or tables are damaged where they hold acknowledged frames: DATA_LOSS, with
// the `locus-store` commands that salvage it).

#include <malloc.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "program/command_line.h"
#include "program/grpc_log.h"
#include "program/logging.h"
#include "program/version.h"
#include "server/auth/token_table.h"
#include "server/locus_server.h"
#include "server/preprocess_config.h"
#include "server/server_options.h"

ABSL_FLAG(std::string, listen, locus::server::ServerOptions{}.listen_address,
          "HOST:PORT to listen on; port 0 picks a free port. Beyond loopback (127.0.0.0/8, ::1, "
          "localhost, unix:) it needs --tls_cert/--tls_key and --token_file or --tls_client_ca, "
          "or --insecure_listen_anywhere");
ABSL_FLAG(std::string, tls_cert, "", "PEM certificate chain of the server: the port speaks TLS");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls_cert (unencrypted)");
ABSL_FLAG(std::string, tls_client_ca, "",
          "PEM CA certificate(s): mutual TLS, every client must present a certificate one of "
          "them signed");
ABSL_FLAG(bool, insecure_listen_anywhere, false,
          "allow a non-loopback --listen without TLS or peer authentication (a trusted network "
          "only)");
ABSL_FLAG(std::string, token_file, "",
          "bearer tokens and their roles (LOCUS-TOKENS 1, hashed; see server/README.md), "
          "reread on SIGHUP; empty = no tokens asked for");
ABSL_FLAG(bool, hash_token, false,
          "read a token from stdin, print its sha256: hash for --token_file, and exit");
ABSL_FLAG(std::string, store, locus::server::ServerOptions{}.store_spec,
          "frame store: rocksdb:DIR (created when absent), postgres:URI (a PostgreSQL + "
          "PostGIS database that replicas share) or memory");
ABSL_FLAG(int32_t, map_workers, locus::server::ServerOptions{}.map_workers,
          "map computation threads; 0 = one per core (at least 2)");
ABSL_FLAG(int32_t, map_nice, locus::server::ServerOptions{}.map_nice,
          "how much lower the map threads' scheduling priority is than ingest's (Linux nice, "
          "0-19; 0 = the same): frames are stored at the scanners' rate under any map load");
ABSL_FLAG(int32_t, map_queue, locus::server::ServerOptions{}.map_queue_capacity,
          "most map requests that may wait for a thread, however small; beyond this "
          "RESOURCE_EXHAUSTED");
ABSL_FLAG(int32_t, max_map_queue_ms, locus::server::ServerOptions{}.max_map_queue_ms,
          "a map is admitted while the estimated work queued ahead of it (cells x frames, at "
          "the rate of recent maps) would delay it at most this long; beyond, "
          "RESOURCE_EXHAUSTED with the time to come back");
ABSL_FLAG(int32_t, ingest_workers, locus::server::ServerOptions{}.ingest_workers,
          "threads that preprocess and store incoming frames (two overlap one frame's "
          "preprocessing with another's synced write)");
ABSL_FLAG(int32_t, ingest_queue, locus::server::ServerOptions{}.ingest_queue_capacity,
          "frames that may wait for an ingest thread; beyond this a frame is refused");
ABSL_FLAG(int64_t, cache_mb, static_cast<int64_t>(locus::server::ServerOptions{}.cache_bytes >> 20),
          "RAM budget (MiB) for decoded frames, least recently used evicted first; the metadata "
          "of every stored frame is kept besides; 0 = no cache");
ABSL_FLAG(int64_t, map_frame_budget_mb,
          static_cast<int64_t>(locus::server::ServerOptions{}.map_budget.frame_bytes >> 20),
          "RAM (MiB) of decoded frames one map holds at once: it loads its frames newest first "
          "in batches within this (at least one frame a batch); >= 1");
ABSL_FLAG(int64_t, retain_mb,
          static_cast<int64_t>(locus::server::ServerOptions{}.retention.max_bytes >> 20),
          "disk budget (MiB of frame records); beyond it the oldest frames are reclaimed; "
          "0 = unlimited");
ABSL_FLAG(int64_t, retain_frames,
          static_cast<int64_t>(locus::server::ServerOptions{}.retention.max_frames),
          "frames kept; beyond it the oldest are reclaimed; 0 = unlimited");
ABSL_FLAG(double, retain_hours, locus::server::ServerOptions{}.retention.max_age_ns / 3600e9,
          "frames acquired more than this many hours before the newest one are reclaimed; "
          "0 = unlimited");
ABSL_FLAG(int64_t, max_clock_ahead_s, locus::server::ServerOptions{}.max_clock_ahead_s,
          "a frame acquired more than this many seconds ahead of the server's clock is refused "
          "(bridge clock skew allowed for); in [1, 315360000]");
ABSL_FLAG(std::string, range_correction_file, "",
          "exit-window coating table (LOCUS-RANGE-CORRECTION 1 format); empty = no correction");
ABSL_FLAG(std::string, leg_geometry, "",
          "leg geometry file (LOCUS-LEG-GEOMETRY 1, see server/README.md); enables leg masking");
ABSL_FLAG(int32_t, watch_min_interval_ms, locus::server::ServerOptions{}.watch_min_interval_ms,
          "WatchElevationMap: least milliseconds between two maps of one watch");
ABSL_FLAG(int32_t, max_watches, locus::server::ServerOptions{}.max_watches,
          "WatchElevationMap: most watches open at once; beyond this RESOURCE_EXHAUSTED");
ABSL_FLAG(std::string, port_file, "",
          "when set, the selected port is written here (atomically) once listening");
ABSL_FLAG(std::string, metrics_listen, locus::server::ServerOptions{}.metrics_listen,
          "HOST:PORT of an HTTP port serving /metrics in the Prometheus text format (port 0 "
          "picks a free one); empty = none. Anyone who reaches it reads the counters (no "
          "secrets): keep it on loopback or a trusted network");
ABSL_FLAG(std::string, metrics_port_file, "",
          "when set, the port serving /metrics is written here (atomically) once listening");
ABSL_FLAG(double, shutdown_grace_s, locus::server::ServerOptions{}.shutdown_grace_s,
          "seconds calls in progress may take to finish on shutdown before they are cancelled");

namespace {

using locus::program::kExitFailure;
using locus::program::kExitUsage;
using locus::program::Log;
using locus::program::LogLevel;

const locus::program::ProgramInfo& Info() {
  static const locus::program::ProgramInfo info{
      .name = "locus-server",
      .usage =
          "locus-server [--listen HOST:PORT] [--store rocksdb:DIR|postgres:URI|memory] "
          "[--flag=value]...\n"
          "Serves locus.v1.TerrainMapService (plus grpc.health.v1 and reflection).",
      .flag_sources = {"server/main.cc"}};
  return info;
}

[[noreturn]] void DieBadFlags(absl::string_view message) {
  std::exit(locus::program::PrintUsageError(Info(), message));
}

// The cache and retention flags, checked: a negative or absurd value exits 2
// naming the flag.
void SetStorageFlags(locus::server::ServerOptions* options) {
  constexpr int64_t kMaxMb = int64_t{1} << 30;  // 1 PiB
  const auto mebibytes = [&](const char* name, int64_t value) -> uint64_t {
    if (value < 0 || value > kMaxMb) {
      DieBadFlags(absl::StrCat("--", name, ": must be in [0, ", kMaxMb, "] MiB, got ", value));
    }
    return static_cast<uint64_t>(value) << 20;
  };
  options->cache_bytes = mebibytes("cache_mb", absl::GetFlag(FLAGS_cache_mb));
  const int64_t map_frame_budget_mb = absl::GetFlag(FLAGS_map_frame_budget_mb);
  if (map_frame_budget_mb < 1) {
    DieBadFlags(absl::StrCat("--map_frame_budget_mb: must be >= 1, got ", map_frame_budget_mb));
  }
  options->map_budget.frame_bytes = mebibytes("map_frame_budget_mb", map_frame_budget_mb);
  options->retention.max_bytes = mebibytes("retain_mb", absl::GetFlag(FLAGS_retain_mb));
  const int64_t frames = absl::GetFlag(FLAGS_retain_frames);
  if (frames < 0) DieBadFlags(absl::StrCat("--retain_frames: must be >= 0, got ", frames));
  options->retention.max_frames = static_cast<uint64_t>(frames);
  const double hours = absl::GetFlag(FLAGS_retain_hours);
  // Up to about 100 years, so the nanoseconds fit in an int64.
  if (!(hours >= 0.0 && hours <= 876000.0)) {
    DieBadFlags(absl::StrCat("--retain_hours: must be in [0, 876000], got ", hours));
  }
  options->retention.max_age_ns = static_cast<int64_t>(std::llround(hours * 3600e9));
}

// Writes "PORT\n" to a temporary file beside `path`, then renames it over
// `path`, so a reader never sees a partial file.
absl::Status WritePortFile(const std::string& path, int port) {
  const std::string tmp = absl::StrCat(path, ".tmp.", getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    out.flush();
    if (!out) return absl::UnavailableError(absl::StrCat("--port_file: cannot write '", tmp, "'"));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return absl::UnavailableError(
        absl::StrCat("--port_file: cannot rename '", tmp, "' to '", path, "'"));
  }
  return absl::OkStatus();
}

// --hash_token: the token on stdin (one line; surrounding whitespace is not
// part of it) to its token-file hash on stdout.
int PrintTokenHash() {
  std::string token;
  std::getline(std::cin, token);
  token = std::string(absl::StripAsciiWhitespace(token));
  if (absl::Status syntax = locus::server::auth::CheckTokenSyntax(token); !syntax.ok()) {
    std::cerr << "locus-server: --hash_token: " << syntax.message() << "\n";
    return kExitUsage;
  }
  std::cout << locus::server::auth::HashToken(token) << std::endl;
  return 0;
}

void ReloadTokens(locus::server::LocusServer& server) {
  absl::StatusOr<std::size_t> reloaded = server.ReloadTokens();
  if (reloaded.ok()) {
    Log(LogLevel::kInfo, "tokens_reloaded",
        {{"message", absl::StrCat("SIGHUP: --token_file reread, ", *reloaded, " tokens")},
         {"tokens", *reloaded}});
  } else {
    Log(LogLevel::kWarning, "tokens_not_reloaded",
        {{"message", absl::StrCat("SIGHUP: --token_file not reloaded, the tokens before stay: ",
                                  reloaded.status().message())}});
  }
}

void ReloadTls(locus::server::LocusServer& server) {
  if (server.options().tls.cert_file.empty()) return;
  if (const absl::Status reloaded = server.ReloadTls(); reloaded.ok()) {
    Log(LogLevel::kInfo, "tls_reloaded",
        {{"message",
          "SIGHUP: --tls_cert, --tls_key (and --tls_client_ca) reread: new "
          "connections get them"}});
  } else {
    Log(LogLevel::kWarning, "tls_not_reloaded",
        {{"message", absl::StrCat("SIGHUP: TLS files not reloaded, the certificate before stays: ",
                                  reloaded.message())}});
  }
}

// The planes of decoded frames, which the frame cache keeps and evicts all
// the time, live outside malloc (core::PlanePool). What malloc serves is
// short-lived: record blocks read from RocksDB (~600 KB), preprocessing's
// and decoding's scratch, maps' grids, gRPC buffers. glibc would map each
// block over its 128 KiB threshold afresh (page faults on every use, a TLB
// shootdown on every free) and return the top of a heap as soon as 128 KiB
// of it is free, to fault it in again on the next frame. A fixed 2 MiB
// threshold serves those blocks from the heap, and a 32 MiB trim threshold
// keeps what they free for the next (figures: server/README.md, "Memory
// and disk"). Fixed thresholds also stop glibc raising them. Set before any
// thread starts; MALLOC_MMAP_THRESHOLD_ and MALLOC_TRIM_THRESHOLD_ in the
// environment still override them for an experiment.
void SetMallocThresholds() {
  constexpr int kMmapThresholdBytes = 2 << 20;
  constexpr int kTrimThresholdBytes = 32 << 20;
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") == nullptr) {
    mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  }
  if (std::getenv("MALLOC_TRIM_THRESHOLD_") == nullptr) {
    mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
  }
}

}  // namespace

int main(int argc, char** argv) {
  SetMallocThresholds();
  const std::vector<std::string> positional =
      locus::program::ParseProgramCommandLine(argc, argv, Info());
  if (!positional.empty()) {
    DieBadFlags(absl::StrCat("unexpected argument '", positional[0], "' (flags only)"));
  }
  if (absl::GetFlag(FLAGS_hash_token)) return PrintTokenHash();
  locus::program::LogGrpcMessages();

  locus::server::ServerOptions options;
  options.listen_address = absl::GetFlag(FLAGS_listen);
  options.tls.cert_file = absl::GetFlag(FLAGS_tls_cert);
  options.tls.key_file = absl::GetFlag(FLAGS_tls_key);
  options.tls.client_ca_file = absl::GetFlag(FLAGS_tls_client_ca);
  options.insecure_listen_anywhere = absl::GetFlag(FLAGS_insecure_listen_anywhere);
  options.token_file = absl::GetFlag(FLAGS_token_file);
  options.store_spec = absl::GetFlag(FLAGS_store);
  options.map_workers = absl::GetFlag(FLAGS_map_workers);
  options.map_nice = absl::GetFlag(FLAGS_map_nice);
  options.map_queue_capacity = absl::GetFlag(FLAGS_map_queue);
  options.max_map_queue_ms = absl::GetFlag(FLAGS_max_map_queue_ms);
  options.ingest_workers = absl::GetFlag(FLAGS_ingest_workers);
  options.ingest_queue_capacity = absl::GetFlag(FLAGS_ingest_queue);
  options.watch_min_interval_ms = absl::GetFlag(FLAGS_watch_min_interval_ms);
  options.max_watches = absl::GetFlag(FLAGS_max_watches);
  options.max_clock_ahead_s = absl::GetFlag(FLAGS_max_clock_ahead_s);
  options.metrics_listen = absl::GetFlag(FLAGS_metrics_listen);
  const std::string metrics_port_file = absl::GetFlag(FLAGS_metrics_port_file);
  options.shutdown_grace_s = absl::GetFlag(FLAGS_shutdown_grace_s);
  const double grace_s = options.shutdown_grace_s;
  const std::string port_file = absl::GetFlag(FLAGS_port_file);
  if (options.listen_address.empty()) DieBadFlags("--listen: must not be empty");
  if (!(grace_s >= 0.0 && grace_s <= 3600.0)) {
    DieBadFlags("--shutdown_grace_s: must be in [0, 3600]");
  }
  SetStorageFlags(&options);
  if (absl::Status applied = locus::server::ApplyPreprocessConfigFiles(
          absl::GetFlag(FLAGS_range_correction_file), absl::GetFlag(FLAGS_leg_geometry),
          &options.preprocess);
      !applied.ok()) {
    DieBadFlags(applied.message());
  }

  // Every thread started from here on inherits the blocked signals; this
  // thread takes them with sigwait, outside any signal handler.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  absl::StatusOr<std::unique_ptr<locus::server::LocusServer>> server =
      locus::server::LocusServer::Start(options);
  if (!server.ok()) {
    // The code tells an operator a damaged store (DATA_LOSS) from a busy one
    // (UNAVAILABLE) at a glance.
    Log(LogLevel::kError, "start_failed",
        {{"code", absl::StatusCodeToString(server.status().code())},
         {"message", server.status().message()}});
    return server.status().code() == absl::StatusCode::kInvalidArgument ? kExitUsage : kExitFailure;
  }
  Log(LogLevel::kInfo, "store_ready",
      {{"message", absl::StrCat((*server)->image_queue().size(), " stored frames listed")},
       {"frames", (*server)->image_queue().size()},
       {"store", options.store_spec},
       {"cache_mib", options.cache_bytes >> 20}});
  for (const auto& [file, port] : {std::pair{port_file, (*server)->port()},
                                   std::pair{metrics_port_file, (*server)->metrics_port()}}) {
    if (file.empty()) continue;
    if (absl::Status written = WritePortFile(file, port); !written.ok()) {
      Log(LogLevel::kError, "start_failed", {{"message", written.message()}});
      (*server)->Shutdown(absl::ZeroDuration());
      return kExitFailure;
    }
  }
  Log(LogLevel::kInfo, "listening",
      {{"address", (*server)->address()},
       {"version", locus::program::VersionLine("locus-server")},
       {"transport", options.tls.cert_file.empty()        ? "plaintext"
                     : options.tls.client_ca_file.empty() ? "TLS"
                                                          : "mutual TLS"},
       {"tokens", options.token_file.empty() ? "none asked for (every caller may do everything)"
                                             : absl::StrCat("from ", options.token_file)}});
  std::cout << "locus-server listening on " << (*server)->address() << std::endl;

  int signal_number = 0;
  while (sigwait(&stop_signals, &signal_number) != 0 || signal_number == SIGHUP) {
    if (signal_number == SIGHUP) {
      ReloadTokens(**server);
      ReloadTls(**server);
      signal_number = 0;
    }
  }
  Log(LogLevel::kInfo, "shutting_down", {{"signal", signal_number}, {"grace_s", grace_s}});
  (*server)->Shutdown(absl::Seconds(grace_s));
  server->reset();
  Log(LogLevel::kInfo, "stopped");
  return 0;
}
