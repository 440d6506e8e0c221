// locus-bridge: the Perception Imaging Manager. Takes tagged frames from a
// source and streams them to the server, waiting for each frame's ack.
//
//   locus-bridge --server ADDR SOURCE [--record FILE]
//       [--tls_ca FILE] [--tls_cert FILE --tls_key FILE] [--token_file FILE]
//
// SOURCE and --record: source_flags.h (sensor_bridge/bridge/README.md).
//
// The token needs role ingest for the source id (server/README.md).
//
// Exit codes: 0 every frame acked OK, 1 a frame was not (refused, or the
// server unreachable), 2 bad usage.

#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "client/command_line.h"
#include "client/terrain_map_client.h"
#include "sensor_bridge/bridge/frame_delivery.h"
#include "sensor_bridge/bridge/frame_source.h"
#include "sensor_bridge/bridge/source_flags.h"

ABSL_FLAG(std::string, server, "", "Server address, host:port (required)");
ABSL_FLAG(double, connect_timeout_s, 10.0, "Wait at most this long for the server, seconds");
ABSL_FLAG(double, ack_timeout_s, 30.0, "Wait at most this long for one frame's ack, seconds");
ABSL_FLAG(int32_t, max_attempts, 5,
          "Tries per frame when the stream fails or the server pushes back, >= 1");
ABSL_FLAG(double, rate_hz, 0.0, "Send at most this many frames a second; 0: as fast as acked");

namespace locus::bridge {
namespace {

const std::string& Usage() {
  static const std::string usage =
      absl::StrCat("locus-bridge --server ADDR ", kSourceUsage, client::kClientSecurityUsage);
  return usage;
}

int UsageError(const std::string& message) {
  std::cerr << "locus-bridge: " << message << "\nusage: " << Usage()
            << "\n(flag names take '-' or '_'; --help lists them)\n";
  return client::kExitUsage;
}

int Failure(const std::string& message) {
  std::cerr << "locus-bridge: " << message << "\n";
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

int Run() {
  const std::string server = absl::GetFlag(FLAGS_server);
  if (server.empty()) return UsageError("--server: required");
  absl::StatusOr<absl::Duration> connect_timeout =
      Seconds(absl::GetFlag(FLAGS_connect_timeout_s), "connect-timeout-s");
  if (!connect_timeout.ok()) return UsageError(std::string(connect_timeout.status().message()));
  absl::StatusOr<absl::Duration> ack_timeout =
      Seconds(absl::GetFlag(FLAGS_ack_timeout_s), "ack-timeout-s");
  if (!ack_timeout.ok()) return UsageError(std::string(ack_timeout.status().message()));
  DeliveryOptions delivery;
  delivery.max_attempts = absl::GetFlag(FLAGS_max_attempts);
  delivery.uploader.ack_timeout = *ack_timeout;
  if (delivery.max_attempts < 1) {
    return UsageError(absl::StrCat("--max-attempts: must be >= 1, got ", delivery.max_attempts));
  }
  delivery.frames_per_s = absl::GetFlag(FLAGS_rate_hz);
  if (!(delivery.frames_per_s >= 0.0) || !std::isfinite(delivery.frames_per_s)) {
    return UsageError(absl::StrCat("--rate-hz: must be >= 0, got ", delivery.frames_per_s));
  }
  delivery.on_retry = [](const RetryNotice& retry) {
    std::cout << absl::StrFormat("frame %s/%d not acked: %s; attempt %d in %s\n",
                                 retry.source_id, retry.frame_id, StatusText(retry.cause),
                                 retry.next_attempt, absl::FormatDuration(retry.wait));
    std::cout.flush();
  };

  absl::StatusOr<std::unique_ptr<FrameSource>> source = MakeSourceFromFlags();
  if (!source.ok()) {
    if (absl::IsInvalidArgument(source.status())) {
      return UsageError(std::string(source.status().message()));
    }
    return Failure(StatusText(source.status()));
  }

  absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
      client::ConnectWithFlags(server);
  if (!client.ok()) return UsageError(std::string(client.status().message()));
  if (absl::Status ready = (*client)->WaitForReady(*connect_timeout); !ready.ok()) {
    return Failure(StatusText(ready));
  }
  absl::StatusOr<std::unique_ptr<FrameDeliverer>> deliverer =
      FrameDeliverer::Create((*client)->channel(), delivery);
  if (!deliverer.ok()) return Failure(StatusText(deliverer.status()));

  const DeliverySummary summary =
      DeliverAll(**source, **deliverer, [](const FrameOutcome& outcome) {
        if (outcome.result.ok()) {
          std::cout << absl::StrFormat(
              "frame %s/%d acked duplicate=%s attempts=%d\n", outcome.source_id, outcome.frame_id,
              outcome.result->duplicate() ? "true" : "false", outcome.attempts);
        } else {
          std::cout << absl::StrFormat("frame %s/%d NOT acked: %s\n", outcome.source_id,
                                       outcome.frame_id, StatusText(outcome.result.status()));
        }
        std::cout.flush();
      });
  const absl::Status closed = (*deliverer)->Close();
  std::cout << absl::StrFormat(
      "summary: %d frames, %d acked (%d duplicates), %d refused, %d retries, %d streams\n",
      summary.frames, summary.acked, summary.duplicates, summary.refused, summary.retries,
      (*deliverer)->streams_opened());
  if (!summary.stopped.ok()) return Failure(absl::StrCat("stopped: ", StatusText(summary.stopped)));
  if (!summary.all_delivered()) {
    return Failure(absl::StrCat(summary.frames - summary.acked, " frame(s) not acked OK"));
  }
  if (!closed.ok()) return Failure(absl::StrCat("closing the stream: ", StatusText(closed)));
  return client::kExitOk;
}

int Main(int argc, char** argv) {
  absl::SetProgramUsageMessage(Usage());
  absl::FlagsUsageConfig usage_config;
  usage_config.contains_help_flags = [](absl::string_view path) {
    return absl::EndsWith(path, "sensor_bridge/bridge/main.cc") ||
           absl::EndsWith(path, "sensor_bridge/bridge/source_flags.cc") ||
           absl::EndsWith(path, "client/command_line.cc");
  };
  usage_config.contains_helpshort_flags = usage_config.contains_help_flags;
  absl::SetFlagsUsageConfig(usage_config);
  absl::StatusOr<client::CommandLine> command_line = client::CommandLine::Prepare(argc, argv);
  if (!command_line.ok()) return UsageError(std::string(command_line.status().message()));
  const std::vector<char*> positional =
      absl::ParseCommandLine(command_line->argc(), command_line->argv());
  if (positional.size() > 1) {
    return UsageError(absl::StrCat("unexpected argument \"", positional[1], "\""));
  }
  return Run();
}

}  // namespace
}  // namespace locus::bridge

int main(int argc, char** argv) { return locus::bridge::Main(argc, argv); }
