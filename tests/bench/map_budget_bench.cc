// A robot standing still: N frames of one spot (one simulated obstacle-course
// frame, re-keyed: new frame_id and acquisition time, same pose) streamed
// through gRPC into a real locus-server (a child process, RocksDB store,
// --cache_mb 32), then foothold maps (1 m^2 at 2.5 cm, 2.5 m ahead of the
// body) that every one of those frames sees. Prints, per N, the map's wall
// time and statistics and the server's VmRSS before and after the maps and
// its peak (VmHWM).
//
//   locus_map_budget_bench [--frames=1500,2000] [--maps=3] [--cache_mb=32]
//                          [--policy=newest|fused] [--extra_server_flag=...]
//                          [--server=PATH]   (another build's locus-server)

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "client/terrain_map_client.h"
#include "core/range_frame.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/bench/proc_status.h"
#include "tests/integration/child_process.h"

#ifndef LOCUS_SERVER_PATH
#error "LOCUS_SERVER_PATH must name the locus-server executable"
#endif

namespace locus {
namespace {

struct BenchOptions {
  std::vector<int> frames = {1500, 2000};
  int maps = 3;
  int cache_mb = 32;
  bool fused = false;
  std::vector<std::string> extra_server_flags;
  std::string server_path = LOCUS_SERVER_PATH;
};

[[noreturn]] void BadArgument(const std::string& arg) {
  std::fprintf(stderr, "locus_map_budget_bench: bad argument '%s'\n", arg.c_str());
  std::exit(2);
}

BenchOptions ParseArgs(int argc, char** argv) {
  BenchOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::size_t eq = arg.find('=');
    const std::string name = arg.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : arg.substr(eq + 1);
    if (name == "--frames") {
      options.frames.clear();
      for (const absl::string_view count : absl::StrSplit(value, ',')) {
        int frames = 0;
        if (!absl::SimpleAtoi(count, &frames) || frames < 1) BadArgument(arg);
        options.frames.push_back(frames);
      }
    } else if (name == "--maps") {
      if (!absl::SimpleAtoi(value, &options.maps) || options.maps < 1) BadArgument(arg);
    } else if (name == "--cache_mb") {
      if (!absl::SimpleAtoi(value, &options.cache_mb) || options.cache_mb < 0) BadArgument(arg);
    } else if (name == "--policy" && (value == "newest" || value == "fused")) {
      options.fused = value == "fused";
    } else if (name == "--server" && !value.empty()) {
      options.server_path = value;
    } else if (name == "--extra_server_flag") {
      options.extra_server_flags.push_back(value);
    } else {
      BadArgument(arg);
    }
  }
  return options;
}

// A "Name:   N kB" field of /proc/PID/status, in MB; -1 when absent.
double StatusMb(int pid, const std::string& name) {
  const long kb = bench::ProcStatusKb(pid, name);
  return kb < 0 ? -1.0 : kb / 1024.0;
}

// The one frame of the spot, re-keyed as the index-th (0-based) of the run.
core::RangeFrame Retagged(const core::RangeFrame& spot, int index) {
  core::RangeFrame frame = spot;
  frame.frame_id = static_cast<uint64_t>(index) + 1;
  frame.acquired_ns = sim::kDefaultWalkEpochNs + int64_t{index} * 100'000'000;
  return frame;
}

v1::MapRequest FootholdRequest(const core::RangeFrame& spot, bool fused) {
  const Eigen::Vector3d body = spot.robot.body_in_world.translation();
  const double x0 = body.x() + 2.5, y0 = body.y() - 0.5;
  v1::MapRequest request;
  for (const auto& [x, y] :
       {std::pair{x0, y0}, {x0 + 1.0, y0}, {x0 + 1.0, y0 + 1.0}, {x0, y0 + 1.0}}) {
    v1::Point2* p = request.add_polygon();
    p->set_x_m(x);
    p->set_y_m(y);
  }
  request.set_resolution_m(0.025);
  request.set_reference_frame(v1::REFERENCE_FRAME_WORLD);
  request.set_policy(fused ? v1::MAP_POLICY_FUSED : v1::MAP_POLICY_NEWEST);
  return request;
}

// Streams `count` frames of the spot into the server (4 streams); false on
// any failure.
bool Ingest(client::TerrainMapClient& client, const core::RangeFrame& spot, int count) {
  std::atomic<int> next{0}, failed{0};
  std::vector<std::thread> streams;
  for (int s = 0; s < 4; ++s) {
    streams.emplace_back([&] {
      auto uploader = client::FrameUploader::Open(client);
      if (!uploader.ok()) {
        ++failed;
        return;
      }
      for (int i = next++; i < count; i = next++) {
        if (!(*uploader)->SendAndWait(Retagged(spot, i)).ok()) ++failed;
      }
      (*uploader)->Close().IgnoreError();
    });
  }
  for (std::thread& stream : streams) stream.join();
  return failed.load() == 0;
}

bool RunOne(const BenchOptions& options, const core::RangeFrame& spot, int frames) {
  const std::string dir = testing::MakeTempDir();
  const std::string port_file = dir + "/port";
  std::vector<std::string> args = {
      "--listen=127.0.0.1:0", "--port_file=" + port_file, "--store=rocksdb:" + dir + "/store",
      absl::StrCat("--cache_mb=", options.cache_mb), "--ingest_workers=2"};
  args.insert(args.end(), options.extra_server_flags.begin(), options.extra_server_flags.end());
  absl::StatusOr<testing::ChildProcess> server =
      testing::ChildProcess::Start(options.server_path, args, dir + "/server.log");
  absl::StatusOr<int> port = server.ok() ? testing::WaitForPortFile(port_file, absl::Seconds(30))
                                         : absl::StatusOr<int>(server.status());
  if (!port.ok()) {
    std::fprintf(stderr, "server did not start: %s\n",
                 testing::ReadFile(dir + "/server.log").c_str());
    return false;
  }
  auto client = client::TerrainMapClient::Connect(absl::StrCat("127.0.0.1:", *port));
  bool ok = client.ok() && (*client)->WaitForReady(absl::Seconds(10)).ok() &&
            Ingest(**client, spot, frames);
  if (!ok) std::fprintf(stderr, "cannot connect or ingest\n");
  const int pid = server->pid();
  std::printf("%d frames of one spot stored: server RSS %.1f MB, peak %.1f MB\n", frames,
              StatusMb(pid, "VmRSS"), StatusMb(pid, "VmHWM"));
  const v1::MapRequest request = FootholdRequest(spot, options.fused);
  for (int m = 0; ok && m < options.maps; ++m) {
    const auto start = std::chrono::steady_clock::now();
    auto reply = (*client)->GetElevationMap(request, absl::Seconds(120));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!reply.ok()) {
      std::printf("  map %d: %s after %.2f s\n", m + 1,
                  std::string(reply.status().message()).c_str(), seconds);
      ok = false;
      break;
    }
    const core::MapStatistics& stats = reply->map.stats;
    std::printf(
        "  map %d: %.2f s wall (solver %.0f ms), %d frames examined, %d used, %lld KNOWN / "
        "%lld OCCLUDED / %lld UNKNOWN; server RSS %.1f MB, peak %.1f MB\n",
        m + 1, seconds, stats.compute_ms, stats.images_examined, stats.subimages_used,
        static_cast<long long>(stats.cells_known), static_cast<long long>(stats.cells_occluded),
        static_cast<long long>(stats.cells_unknown), StatusMb(pid, "VmRSS"),
        StatusMb(pid, "VmHWM"));
    std::fflush(stdout);
  }
  server->Signal(SIGTERM);
  const absl::StatusOr<int> exit_code = server->Wait(absl::Seconds(30));
  std::error_code error;
  std::filesystem::remove_all(dir, error);
  return ok && exit_code.ok() && *exit_code == 0;
}

int Run(const BenchOptions& options) {
  sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 11);
  const core::RangeFrame spot = walk.NextFrame();
  std::printf("one spot: a %d x %d obstacle-course frame, --cache_mb=%d, policy %s\n",
              spot.scanner.rows, spot.scanner.cols, options.cache_mb,
              options.fused ? "fused" : "newest");
  bool ok = true;
  for (const int frames : options.frames) ok = RunOne(options, spot, frames) && ok;
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace locus

int main(int argc, char** argv) { return locus::Run(locus::ParseArgs(argc, argv)); }
