// locus-bridge: the Perception Imaging Manager. Takes tagged frames from a
// source and streams them to the server, waiting for each frame's ack.
//
//   locus-bridge --server ADDR SOURCE [--record FILE]
//       [--spool DIR] [--spool-mb N] [--trigger-socket PATH] [--period-s S]
//       [--rate-hz R] [--quiet]
//       [--tls_ca FILE] [--tls_cert FILE --tls_key FILE] [--token_file FILE]
//
// SOURCE and --record: source_flags.h (sensor_bridge/bridge/README.md).
//
// The token needs role ingest for the source id (server/README.md).
//
// Exit codes: 0 every frame acked OK (or SIGTERM with the rest kept in the
// spool on disk), 1 a frame was refused, dropped or not delivered, 2 bad
// usage.

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "absl/time/time.h"
#include "client/command_line.h"
#include "client/terrain_map_client.h"
#include "program/command_line.h"
#include "program/logging.h"
#include "sensor_bridge/bridge/acquisition_trigger.h"
#include "sensor_bridge/bridge/bridge_run.h"
#include "sensor_bridge/bridge/delivery_progress.h"
#include "sensor_bridge/bridge/frame_delivery.h"
#include "sensor_bridge/bridge/frame_source.h"
#include "sensor_bridge/bridge/frame_spool.h"
#include "sensor_bridge/bridge/server_calibration.h"
#include "sensor_bridge/bridge/source_flags.h"
#include "sensor_bridge/bridge/trigger_socket.h"

ABSL_DECLARE_FLAG(locus::program::LogFormat, log_format);

ABSL_FLAG(std::string, server, "", "Server address, host:port (required)");
ABSL_FLAG(double, connect_timeout_s, 10.0, "Wait at most this long for the server, seconds");
ABSL_FLAG(double, ack_timeout_s, 30.0, "Wait at most this long for one frame's ack, seconds");
ABSL_FLAG(int32_t, max_attempts, 0,
          "Tries per frame when the stream fails or the server pushes back, then the bridge "
          "stops; 0: no limit (until SIGTERM)");
ABSL_FLAG(double, rate_hz, 0.0,
          "The simulated walk's body moves (frames) a second; 0: as fast as frames are made");
ABSL_FLAG(std::string, spool, "",
          "Directory of the on-disk spool (frames wait there until acked, across restarts "
          "and crashes); empty: in memory, lost when the bridge stops");
ABSL_FLAG(int32_t, spool_mb, 256,
          "Bound of the spool, MiB; when full the oldest unsent frames are dropped");
ABSL_FLAG(std::string, trigger_socket, "",
          "Unix socket where the walking system writes \"move-complete\" after each body move "
          "to trigger one acquisition (sensor_bridge/README.md)");
ABSL_FLAG(double, period_s, 0.0, "Also acquire every this many seconds; 0: off");
ABSL_FLAG(bool, quiet, false, "No progress display and no line per frame");
ABSL_FLAG(double, progress_interval_s, 10.0,
          "Seconds between progress log lines when stderr is not a terminal");

namespace locus::bridge {
namespace {

const std::string& Usage() {
  static const std::string usage = absl::StrCat(
      "locus-bridge --server ADDR ", kSourceUsage,
      " [--spool DIR] [--spool-mb N] [--trigger-socket PATH] [--period-s S] [--rate-hz R] "
      "[--quiet]",
      client::kClientSecurityUsage);
  return usage;
}

const program::ProgramInfo& Info() {
  static const program::ProgramInfo info{
      .name = "locus-bridge",
      .usage = Usage(),
      .flag_sources = {"sensor_bridge/bridge/main.cc", "sensor_bridge/bridge/source_flags.cc",
                       "client/command_line.cc"}};
  return info;
}

int UsageError(const std::string& message) { return program::PrintUsageError(Info(), message); }

// Exit 1, logged as the error event "failed".
int Failure(const std::string& message) {
  program::Log(program::LogLevel::kError, "failed", {{"message", message}});
  return client::kExitFailure;
}

std::string StatusText(const absl::Status& status) {
  return absl::StrCat(absl::StatusCodeToString(status.code()), ": ", status.message());
}

absl::StatusOr<absl::Duration> Seconds(double seconds, const char* flag) {
  if (!std::isfinite(seconds) || seconds <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("--", flag, ": must be > 0, got ", seconds));
  }
  return absl::Seconds(seconds);
}

// SIGTERM and SIGINT stop the run (the rest stays in the spool); they are
// blocked in every thread and taken by this one.
class StopOnSignals {
 public:
  StopOnSignals() {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGTERM);
    sigaddset(&signals_, SIGINT);
    pthread_sigmask(SIG_BLOCK, &signals_, nullptr);
  }
  // `say` logs that `signal` ("SIGTERM") stops the run.
  void Watch(BridgeRun& run, std::function<void(const char* signal)> say) {
    thread_ = std::thread([this, &run, say = std::move(say)] {
      const timespec tick{0, 100'000'000};
      while (!done_) {
        const int signal = sigtimedwait(&signals_, nullptr, &tick);
        if (signal <= 0) continue;
        say(signal == SIGTERM ? "SIGTERM" : "SIGINT");
        run.Stop();
      }
    });
  }
  ~StopOnSignals() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  sigset_t signals_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// A line printed while the run goes: above the progress display, which
// may share the terminal.
void PrintLine(std::optional<ProgressReporter>& display, std::FILE* stream,
               const std::string& line) {
  if (display.has_value()) {
    display->PrintAbove(stream, line);
  } else {
    std::fputs(line.c_str(), stream);
    std::fflush(stream);
  }
}

std::string OutcomeLine(const FrameOutcome& outcome) {
  if (outcome.result.ok()) {
    return absl::StrFormat("frame %s/%d acked duplicate=%s attempts=%d\n", outcome.source_id,
                           outcome.frame_id, outcome.result->duplicate() ? "true" : "false",
                           outcome.attempts);
  }
  return absl::StrFormat("frame %s/%d NOT acked: %s\n", outcome.source_id, outcome.frame_id,
                         StatusText(outcome.result.status()));
}

// The calibration in use (ServerCalibration::Fetch's line), said at the
// start and when it changes: a line of its own for a person, the info event
// "calibration" (message) with --log_format=json.
void SayCalibration(std::optional<ProgressReporter>& display, const std::string& line) {
  if (line.empty()) return;
  if (absl::GetFlag(FLAGS_log_format) == program::LogFormat::kJson) {
    absl::string_view note = line;
    absl::ConsumePrefix(&note, "locus-bridge: calibration: ");
    absl::ConsumeSuffix(&note, "\n");
    program::Log(program::LogLevel::kInfo, "calibration", {{"message", note}});
  } else {
    PrintLine(display, stderr, line);
  }
}

// A log event while the run goes: above the progress display, which may
// share stderr's terminal.
void LogAbove(std::optional<ProgressReporter>& display, program::LogLevel level,
              absl::string_view event, std::initializer_list<program::LogField> fields) {
  if (display.has_value()) {
    display->WithDisplayErased([&] { program::Log(level, event, fields); });
  } else {
    program::Log(level, event, fields);
  }
}

void LogDropped(std::optional<ProgressReporter>& display, const std::vector<std::string>& dropped,
                const BridgeCounters& counters) {
  for (const std::string& key : dropped) {
    LogAbove(display, program::LogLevel::kWarning, "spool_full",
             {{"frame", key},
              {"dropped", counters.dropped},
              {"waiting", counters.spooled},
              {"message", absl::StrFormat("SPOOL FULL (--spool-mb %d): dropped frame %s, the "
                                          "oldest not sent",
                                          absl::GetFlag(FLAGS_spool_mb), key)}});
  }
}

int Run() {
  // Outlives every thread that prints through it (the signals' included).
  std::optional<ProgressReporter> progress;
  StopOnSignals signals;  // before any thread starts
  const std::string server = absl::GetFlag(FLAGS_server);
  if (server.empty()) return UsageError("--server: required");
  absl::StatusOr<absl::Duration> connect_timeout =
      Seconds(absl::GetFlag(FLAGS_connect_timeout_s), "connect-timeout-s");
  if (!connect_timeout.ok()) return UsageError(std::string(connect_timeout.status().message()));
  absl::StatusOr<absl::Duration> ack_timeout =
      Seconds(absl::GetFlag(FLAGS_ack_timeout_s), "ack-timeout-s");
  if (!ack_timeout.ok()) return UsageError(std::string(ack_timeout.status().message()));
  absl::StatusOr<absl::Duration> progress_interval =
      Seconds(absl::GetFlag(FLAGS_progress_interval_s), "progress-interval-s");
  if (!progress_interval.ok()) {
    return UsageError(std::string(progress_interval.status().message()));
  }
  DeliveryOptions delivery;
  delivery.max_attempts = absl::GetFlag(FLAGS_max_attempts);
  delivery.uploader.ack_timeout = *ack_timeout;
  delivery.jitter = 0.2;
  if (delivery.max_attempts < 0) {
    return UsageError(
        absl::StrCat("--max-attempts: must be >= 0 (0: no limit), got ", delivery.max_attempts));
  }
  const double rate_hz = absl::GetFlag(FLAGS_rate_hz);
  if (!(rate_hz >= 0.0) || !std::isfinite(rate_hz)) {
    return UsageError(absl::StrCat("--rate-hz: must be >= 0, got ", rate_hz));
  }
  const double period_s = absl::GetFlag(FLAGS_period_s);
  if (!(period_s >= 0.0) || !std::isfinite(period_s)) {
    return UsageError(absl::StrCat("--period-s: must be >= 0 (0: off), got ", period_s));
  }
  const int32_t spool_mb = absl::GetFlag(FLAGS_spool_mb);
  if (spool_mb < 1) return UsageError(absl::StrCat("--spool-mb: must be >= 1, got ", spool_mb));
  const bool quiet = absl::GetFlag(FLAGS_quiet);
  delivery.on_retry = [&progress](const RetryNotice& retry) {
    PrintLine(progress, stdout,
              absl::StrFormat("frame %s/%d not acked: %s; attempt %d in %s\n", retry.source_id,
                              retry.frame_id, StatusText(retry.cause), retry.next_attempt,
                              absl::FormatDuration(retry.wait)));
  };

  std::string calibration_note;
  absl::StatusOr<std::shared_ptr<ServerCalibration>> calibration =
      CalibrationFromFlags(&calibration_note);
  if (!calibration.ok()) return UsageError(std::string(calibration.status().message()));
  absl::StatusOr<std::unique_ptr<FrameSource>> source = MakeSourceFromFlags(*calibration);
  if (!source.ok()) {
    if (absl::IsInvalidArgument(source.status())) {
      return UsageError(std::string(source.status().message()));
    }
    return Failure(StatusText(source.status()));
  }
  absl::StatusOr<std::unique_ptr<FrameSpool>> spool =
      FrameSpool::Open({.dir = absl::GetFlag(FLAGS_spool),
                        .max_bytes = int64_t{spool_mb} << 20,
                        .source_key = SourceKeyFromFlags()});
  if (!spool.ok()) return UsageError(std::string(spool.status().message()));

  absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
      client::ConnectWithFlags(server);
  if (!client.ok()) return UsageError(std::string(client.status().message()));
  if (absl::Status ready = (*client)->WaitForReady(*connect_timeout); !ready.ok()) {
    // Without a spool on disk there is nowhere for the frames to wait.
    if (!(*spool)->on_disk()) return Failure(StatusText(ready));
    program::Log(
        program::LogLevel::kWarning, "server_unreachable",
        {{"status", StatusText(ready)}, {"message", "acquiring into the spool meanwhile"}});
  }
  if (*calibration == nullptr) {
    SayCalibration(progress, absl::StrCat("locus-bridge: calibration: ", calibration_note, "\n"));
  } else {
    // Asked again whenever a new stream is answered: the server may have a
    // newer one (locus-calibrate --apply) after a restart.
    SayCalibration(progress, (*calibration)->Fetch(**client));
    delivery.on_stream_answered = [&progress, &calibration, &client](int64_t) {
      const std::string changed = (*calibration)->Fetch(**client);
      SayCalibration(progress, changed);
    };
  }
  absl::StatusOr<std::unique_ptr<FrameDeliverer>> deliverer =
      FrameDeliverer::Create((*client)->channel(), delivery);
  if (!deliverer.ok()) return Failure(StatusText(deliverer.status()));

  AcquisitionTrigger trigger;
  const std::string socket_path = absl::GetFlag(FLAGS_trigger_socket);
  const bool external_trigger = !socket_path.empty() || period_s > 0.0;
  BridgeRun run(
      **source, **spool, **deliverer, trigger,
      {.free_running = !external_trigger && !SourceIsSimulatedWalk(),
       .on_frame =
           quiet ? std::function<void(const FrameOutcome&)>()
                 : [&progress](const FrameOutcome&
                                   outcome) { PrintLine(progress, stdout, OutcomeLine(outcome)); },
       .on_dropped =
           [&progress](const std::vector<std::string>& dropped, const BridgeCounters& counters) {
             LogDropped(progress, dropped, counters);
           }});
  std::unique_ptr<TriggerSocket> socket;
  if (!socket_path.empty()) {
    absl::StatusOr<std::unique_ptr<TriggerSocket>> listening =
        TriggerSocket::Listen(socket_path, trigger);
    if (!listening.ok()) return UsageError(std::string(listening.status().message()));
    socket = *std::move(listening);
    program::Log(program::LogLevel::kInfo, "trigger_socket", {{"path", socket_path}});
  }
  if ((*spool)->counters().resumed > 0 || (*spool)->resume_position() > 0) {
    program::Log(program::LogLevel::kInfo, "spool_resumed",
                 {{"spool", absl::GetFlag(FLAGS_spool)},
                  {"waiting", (*spool)->counters().resumed},
                  {"resumes_after_frame", (*spool)->resume_position()}});
  }
  if (!quiet) {
    // A line redrawn in place is for a person; with --log_format=json the
    // progress is logged.
    const bool terminal =
        isatty(STDERR_FILENO) == 1 && absl::GetFlag(FLAGS_log_format) == program::LogFormat::kText;
    progress.emplace([&run] { return run.counters(); }, stderr, terminal,
                     terminal ? absl::Milliseconds(500) : *progress_interval);
  }
  run.Start();
  signals.Watch(run, [&progress](const char* signal) {
    LogAbove(progress, program::LogLevel::kWarning, "stopping",
             {{"signal", signal}, {"message", "frames not acked stay in the spool"}});
  });
  std::optional<PeriodicTrigger> periodic;
  if (period_s > 0.0) periodic.emplace(trigger, absl::Seconds(period_s));
  // The simulator's walking system triggers each acquisition unless another does.
  std::optional<SimulatedWalkingSystem> walker;
  if (!external_trigger && SourceIsSimulatedWalk()) walker.emplace(trigger, rate_hz);

  const absl::Status stopped = run.Wait();
  trigger.Close(absl::FailedPreconditionError("the bridge has stopped"));
  walker.reset();
  periodic.reset();
  socket.reset();
  if (progress.has_value()) progress->Stop();
  const absl::Status closed = (*deliverer)->Close();
  const absl::Status saved = (*spool)->SaveState();
  BridgeCounters counters = run.counters();
  counters.streams = (*deliverer)->streams_opened();
  if (!(*spool)->on_disk()) {
    // Frames left in memory die with the bridge.
    counters.dropped += counters.spooled;
  }
  std::cout << SummaryText(counters);
  std::cout.flush();
  if (!saved.ok()) return Failure(absl::StrCat("saving the spool state: ", StatusText(saved)));
  if (!stopped.ok()) return Failure(absl::StrCat("stopped: ", StatusText(stopped)));
  if (counters.lost() > 0) {
    return Failure(absl::StrCat(counters.lost(), " frame(s) refused, dropped or damaged"));
  }
  if (run.stopped_by_request()) return client::kExitOk;  // the rest waits in the spool
  if (counters.spooled > 0) {
    return Failure(absl::StrCat(counters.spooled, " frame(s) not acked OK"));
  }
  if (!closed.ok()) return Failure(absl::StrCat("closing the stream: ", StatusText(closed)));
  return client::kExitOk;
}

int Main(int argc, char** argv) {
  const std::vector<std::string> positional = program::ParseProgramCommandLine(argc, argv, Info());
  if (!positional.empty()) {
    return UsageError(absl::StrCat("unexpected argument \"", positional[0], "\""));
  }
  return Run();
}

}  // namespace
}  // namespace locus::bridge

int main(int argc, char** argv) { return locus::bridge::Main(argc, argv); }
