// locus-load: load tests of map-request throughput.
//
//   locus-load --server ADDR --concurrency C (--requests N | --duration_s S)
//       [--rate R] [--warmup_s S] [--mix foothold|site|body|custom]
//       [--policy newest|fused] [--seed N] [--region "x,y;..."] [--json FILE]
//       [custom: --frame world|body --polygon "x,y;..." --resolution M]
//       [--tls_ca FILE] [--tls_cert FILE --tls_key FILE] [--token_file FILE]
//
// Closed loop by default (C callers, each sending its next request when its
// last completes); with --rate, open loop at R requests a second, latency
// counted from each request's due time. Foothold requests go to random
// points the stored frames see (a coarse body-frame map finds them; or
// --region, a world polygon). Targets only the address it is given.
// Exit codes: 0 run done (errors are counted, not fatal), 1 the run could
// not start (server unreachable, nothing seen), 2 bad usage.

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "client/command_line.h"
#include "client/load/load_report.h"
#include "client/load/load_runner.h"
#include "client/load/map_request_mix.h"
#include "client/map_request_builder.h"
#include "client/terrain_map_client.h"
#include "program/command_line.h"

ABSL_FLAG(std::string, server, "", "Server address, host:port (required)");
ABSL_FLAG(int32_t, concurrency, 1, "Requests in flight at most");
ABSL_FLAG(uint64_t, requests, 0, "Measured requests (give this or --duration_s)");
ABSL_FLAG(double, duration_s, 0.0, "Measured seconds (give this or --requests)");
ABSL_FLAG(double, rate, 0.0, "Open loop at this many requests a second; 0: closed loop");
ABSL_FLAG(double, warmup_s, 0.0, "Seconds of requests sent first and not measured");
ABSL_FLAG(std::string, mix, "foothold", "What to ask for: foothold | site | body | custom");
ABSL_FLAG(std::string, policy, "newest", "Map policy: newest | fused");
ABSL_FLAG(uint64_t, seed, 1, "Seed of the foothold positions");
ABSL_FLAG(std::string, region, "",
          "World polygon \"x1,y1;...\" to place foothold and site requests in; empty: found "
          "from a coarse map of what the stored frames see");
ABSL_FLAG(double, discover_radius_m, 20.0,
          "Half-side of the square about the newest body pose searched for seen ground");
ABSL_FLAG(double, deadline_s, 10.0, "Deadline of each request, seconds");
ABSL_FLAG(double, interval_s, 0.0,
          "Also report the latency figures by window of this many seconds; 0: not");
ABSL_FLAG(double, wait_s, 10.0, "Wait this long for the server to answer before starting");
ABSL_FLAG(std::string, json, "", "Also write the figures as JSON to this file");
ABSL_FLAG(std::string, frame, "", "custom: map frame, world | body");
ABSL_FLAG(std::string, polygon, "", "custom: region in the map frame, \"x1,y1;x2,y2;...\"");
ABSL_FLAG(double, resolution, 0.0, "custom: cell edge in metres");

namespace locus::load {
namespace {

using client::kExitFailure;
using client::kExitOk;
using client::kExitUsage;

const std::string& Usage() {
  static const std::string usage = absl::StrCat(
      "locus-load --server ADDR --concurrency C (--requests N | --duration_s S) [--rate R] "
      "[--warmup_s S] [--mix foothold|site|body|custom] [--policy newest|fused] [--seed N] "
      "[--region \"x,y;...\"] [--json FILE] [custom: --frame F --polygon P --resolution M]",
      client::kClientSecurityUsage);
  return usage;
}
constexpr double kDiscoveryResolutionM = 0.25;

const program::ProgramInfo& Info() {
  static const program::ProgramInfo info{
      .name = "locus-load",
      .usage = Usage(),
      .flag_sources = {"client/load/main_load.cc", "client/command_line.cc"}};
  return info;
}

int UsageError(const absl::Status& status) {
  return program::PrintUsageError(Info(), status.message());
}

// Exit 1, logged as the error event "failed" (what, status).
int Failure(const std::string& what, const absl::Status& status) {
  return program::LogFailure(what, status);
}

absl::StatusOr<LoadOptions> OptionsFromFlags() {
  LoadOptions options;
  options.concurrency = absl::GetFlag(FLAGS_concurrency);
  options.requests = absl::GetFlag(FLAGS_requests);
  const double duration_s = absl::GetFlag(FLAGS_duration_s);
  const double warmup_s = absl::GetFlag(FLAGS_warmup_s);
  const double deadline_s = absl::GetFlag(FLAGS_deadline_s);
  const double interval_s = absl::GetFlag(FLAGS_interval_s);
  for (const auto& [name, value] : {std::pair{"--duration_s", duration_s},
                                    {"--warmup_s", warmup_s},
                                    {"--deadline_s", deadline_s},
                                    {"--interval_s", interval_s}}) {
    if (!std::isfinite(value) || value < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": must be finite and >= 0"));
    }
  }
  options.duration = absl::Seconds(duration_s);
  options.warmup = absl::Seconds(warmup_s);
  options.deadline = absl::Seconds(deadline_s);
  options.rate_per_s = absl::GetFlag(FLAGS_rate);
  options.interval = absl::Seconds(interval_s);
  if (absl::Status valid = ValidateLoadOptions(options); !valid.ok()) return valid;
  return options;
}

absl::StatusOr<v1::MapPolicy> PolicyFromFlag() {
  const std::string policy = absl::GetFlag(FLAGS_policy);
  if (policy == "newest") return v1::MAP_POLICY_NEWEST;
  if (policy == "fused") return v1::MAP_POLICY_FUSED;
  return absl::InvalidArgumentError(
      absl::StrCat("--policy: '", policy, "' is not one of newest, fused"));
}

absl::StatusOr<v1::MapRequest> CustomRequestFromFlags() {
  client::MapRequestFlags flags;
  flags.frame = absl::GetFlag(FLAGS_frame);
  flags.polygon = absl::GetFlag(FLAGS_polygon);
  flags.resolution_m = absl::GetFlag(FLAGS_resolution);
  if (flags.frame.empty() || flags.polygon.empty() || flags.resolution_m == 0.0) {
    return absl::InvalidArgumentError("--mix custom: needs --frame, --polygon and --resolution");
  }
  return client::BuildMapRequest(flags);
}

int RunFromFlags() {
  const std::string server = absl::GetFlag(FLAGS_server);
  if (server.empty()) return UsageError(absl::InvalidArgumentError("--server: required"));
  absl::StatusOr<LoadOptions> options = OptionsFromFlags();
  if (!options.ok()) return UsageError(options.status());
  absl::StatusOr<Mix> mix = ParseMix(absl::GetFlag(FLAGS_mix));
  if (!mix.ok()) return UsageError(mix.status());
  absl::StatusOr<v1::MapPolicy> policy = PolicyFromFlag();
  if (!policy.ok()) return UsageError(policy.status());
  v1::MapRequest custom;
  if (*mix == Mix::kCustom) {
    absl::StatusOr<v1::MapRequest> request = CustomRequestFromFlags();
    if (!request.ok()) return UsageError(request.status());
    custom = *std::move(request);
    custom.set_policy(*policy);
  }

  absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
      client::ConnectWithFlags(server);
  if (!client.ok()) return UsageError(client.status());
  if (absl::Status ready = (*client)->WaitForReady(absl::Seconds(absl::GetFlag(FLAGS_wait_s)));
      !ready.ok()) {
    return Failure(absl::StrCat("reaching ", server), ready);
  }
  SeenRegion seen;
  if (*mix == Mix::kFoothold || *mix == Mix::kSite) {
    absl::StatusOr<SeenRegion> found;
    if (const std::string region = absl::GetFlag(FLAGS_region); !region.empty()) {
      absl::StatusOr<std::vector<v1::Point2>> polygon = client::ParsePolygonFlag(region);
      if (!polygon.ok()) return UsageError(polygon.status());
      found = RegionFromPolygon(*polygon);
      if (!found.ok()) return UsageError(found.status());
    } else {
      found = DiscoverSeenRegion(**client, absl::GetFlag(FLAGS_discover_radius_m),
                                 kDiscoveryResolutionM, absl::Seconds(60));
      if (!found.ok()) return Failure("finding the seen region", found.status());
    }
    seen = *std::move(found);
  }

  MapRequestMix requests(*mix, std::move(seen), std::move(custom), *policy,
                         absl::GetFlag(FLAGS_seed));
  LoadResult result = RunLoad((*client)->stub(), requests, *options);
  const RunDescription run{server, absl::GetFlag(FLAGS_mix), options->concurrency,
                           options->rate_per_s};
  std::cout << FormatTextReport(run, result) << std::flush;
  if (const std::string json = absl::GetFlag(FLAGS_json); !json.empty()) {
    std::ofstream out(json);
    out << FormatJsonReport(run, result);
    if (!out.good()) {
      return Failure(absl::StrCat("writing --json ", json), absl::UnavailableError("write"));
    }
  }
  return kExitOk;
}

int Main(int argc, char** argv) {
  const std::vector<std::string> positional = program::ParseProgramCommandLine(argc, argv, Info());
  if (!positional.empty()) {
    return UsageError(
        absl::InvalidArgumentError(absl::StrCat("unexpected argument \"", positional[0], "\"")));
  }
  return RunFromFlags();
}

}  // namespace
}  // namespace locus::load

int main(int argc, char** argv) { return locus::load::Main(argc, argv); }
