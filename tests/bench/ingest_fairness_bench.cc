// Ingest ack latency of rovers streaming at their scanner's rate, without
// and with a map load that keeps every map thread busy, with the map threads
// niced (the server's policy, --map_nice 19) and not (--map_nice 0), side by
// side. An in-process locus-server (memory store) on this machine's cores.
//
//   locus_ingest_fairness_bench [--rovers=4] [--frames=20] [--rate_hz=2]
//                               [--image_size=256] [--map_workers=0]
//                               [--map_callers=0] [--nice=19]
//
// --map_workers 0: one per core (the server's default); --map_callers 0:
// twice the map workers. Each row: a fresh server; the frames' latency
// counts from each frame's due time to its ack (p50 / p90 / p99 / max, ms),
// the most frames of one rover due and unacked at once, maps served per
// second during the run, and the machine's 1-minute load average at the start.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "program/logging.h"
#include "server/locus_server.h"
#include "tests/server/rover_fleet.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"

namespace locus {
namespace {

struct BenchOptions {
  int rovers = 4;
  int frames = 20;
  int rate_hz = 2;
  int image_size = 256;
  int map_workers = 0;
  int map_callers = 0;
  int nice = server::ServerOptions{}.map_nice;
};

bool ParseArgs(int argc, char** argv, BenchOptions* options) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::size_t eq = arg.find('=');
    const std::string name = arg.substr(0, eq),
                      value = eq == std::string::npos ? "" : arg.substr(eq + 1);
    int* field = name == "--rovers"        ? &options->rovers
                 : name == "--frames"      ? &options->frames
                 : name == "--rate_hz"     ? &options->rate_hz
                 : name == "--image_size"  ? &options->image_size
                 : name == "--map_workers" ? &options->map_workers
                 : name == "--map_callers" ? &options->map_callers
                 : name == "--nice"        ? &options->nice
                                           : nullptr;
    if (field == nullptr || !absl::SimpleAtoi(value, field) || *field < 0) {
      std::fprintf(stderr, "%s: unknown flag or bad value (see the file's comment)\n", arg.c_str());
      return false;
    }
  }
  return true;
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one;
}

void RunRow(const BenchOptions& options, int nice, bool map_load) {
  server::ServerOptions server_options;
  server_options.listen_address = "";
  server_options.store_spec = "memory";
  server_options.map_workers = options.map_workers;
  server_options.map_nice = nice;
  absl::StatusOr<std::unique_ptr<server::LocusServer>> server =
      server::LocusServer::Start(server_options);
  if (!server.ok()) {
    std::fprintf(stderr, "server: %s\n", server.status().ToString().c_str());
    std::exit(1);
  }
  std::shared_ptr<grpc::Channel> channel = (*server)->InProcessChannel();
  {
    auto stub = v1::TerrainMapService::NewStub(channel);
    server::testing::StreamAll(
        *stub,
        {server::testing::MakePlaneFrameProto({.source_id = "seed", .rows = 128, .cols = 128})});
  }
  const std::string load_average = LoadAverage();
  const int workers = (*server)->map_pool().threads();
  std::unique_ptr<server::testing::MapLoad> load;
  if (map_load) {
    load = std::make_unique<server::testing::MapLoad>(
        channel, server::testing::FineFrontSquareMapRequest(),
        options.map_callers > 0 ? options.map_callers : 2 * workers);
  }
  const absl::Time start = absl::Now();
  const server::testing::RoverFleetResult fleet =
      server::testing::RunRoverFleet(channel, {.rovers = options.rovers,
                                               .rate_hz = static_cast<double>(options.rate_hz),
                                               .frames_per_rover = options.frames,
                                               .image_size = options.image_size});
  const double seconds = absl::ToDoubleSeconds(absl::Now() - start);
  const uint64_t maps = load != nullptr ? load->served() : 0;
  if (load != nullptr) load->Stop();
  using server::testing::Quantile;
  std::printf("%-8d %-8s %7d %7d/%-5d %7.1f %7.1f %7.1f %7.1f %8d %8.0f %6s\n", nice,
              map_load ? "yes" : "no", workers, fleet.frames_acked_ok, fleet.frames_due,
              Quantile(fleet.ack_latency_ms, 0.5), Quantile(fleet.ack_latency_ms, 0.9),
              Quantile(fleet.ack_latency_ms, 0.99), Quantile(fleet.ack_latency_ms, 1.0),
              fleet.max_backlog, maps / seconds, load_average.c_str());
  std::fflush(stdout);
}

}  // namespace
}  // namespace locus

int main(int argc, char** argv) {
  locus::BenchOptions options;
  if (!locus::ParseArgs(argc, argv, &options)) return 2;
  // Not a line per call.
  locus::program::InitLogging("locus_ingest_fairness_bench", locus::program::LogFormat::kText,
                              locus::program::LogLevel::kWarning);
  std::printf(
      "%d rovers at %d Hz, %d frames each, %dx%d; map load: %s callers\n", options.rovers,
      options.rate_hz, options.frames, options.image_size, options.image_size,
      options.map_callers > 0 ? std::to_string(options.map_callers).c_str() : "2 x map workers");
  std::printf("%-8s %-8s %7s %13s %7s %7s %7s %7s %8s %8s %6s\n", "map_nice", "map_load", "workers",
              "acked", "p50_ms", "p90_ms", "p99_ms", "max_ms", "backlog", "maps/s", "load1");
  for (int nice : {0, options.nice}) {
    for (bool map_load : {false, true}) locus::RunRow(options, nice, map_load);
  }
  return 0;
}
