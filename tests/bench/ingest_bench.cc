// Ingest through gRPC into a real locus-server (a child process) with a
// RocksDB store: durable (synced) writes, a decoded-frame cache budget, and
// the server's resident memory as frames accumulate.
//
//   locus_ingest_bench [--frames=2000] [--streams=4] [--ingest_workers=2]
//                      [--cache_mb=32] [--pool=40] [--extra_server_flag=...]
//
// Frames come from a pool of simulated obstacle-course frames (the simulator
// takes ~45 ms a frame), each sent re-tagged: a new frame_id, acquisition
// time (0.5 s apart) and body pose (the walk continues along +x), so every
// frame is a new key the server preprocesses and stores. Prints the server's
// VmRSS (/proc/PID/status) after 100, 500, 1000 and 2000 acked frames, and
// frames/s overall and from frame 500 on.

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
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
  int frames = 2000;
  int streams = 4;
  int ingest_workers = 2;
  int cache_mb = 32;
  int pool = 40;
  std::vector<std::string> extra_server_flags;
};

BenchOptions ParseArgs(int argc, char** argv) {
  BenchOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::size_t eq = arg.find('=');
    const std::string name = arg.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : arg.substr(eq + 1);
    int* field = name == "--frames"           ? &options.frames
                 : name == "--streams"        ? &options.streams
                 : name == "--ingest_workers" ? &options.ingest_workers
                 : name == "--cache_mb"       ? &options.cache_mb
                 : name == "--pool"           ? &options.pool
                                              : nullptr;
    if (name == "--extra_server_flag") {
      options.extra_server_flags.push_back(value);
    } else if (field == nullptr || !absl::SimpleAtoi(value, field) || *field < 1) {
      std::fprintf(stderr, "locus_ingest_bench: bad argument '%s'\n", arg.c_str());
      std::exit(2);
    }
  }
  return options;
}

// Resident set of process `pid` (kB).
long RssKb(int pid) { return bench::ProcStatusKb(pid, "VmRSS"); }

uint64_t BytesUnder(const std::string& dir) {
  uint64_t bytes = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir, error)) {
    if (entry.is_regular_file()) bytes += entry.file_size();
  }
  return bytes;
}

// Frame `index` (0-based) of the run: pool frame index % pool, re-keyed and
// moved along the walk.
core::RangeFrame Retagged(const std::vector<core::RangeFrame>& pool, int index) {
  const int n = static_cast<int>(pool.size());
  core::RangeFrame frame = pool[index % n];
  const double lap_m = 0.5 * n;  // the walk's default step is 0.5 m
  frame.frame_id = static_cast<uint64_t>(index) + 1;
  frame.acquired_ns = sim::kDefaultWalkEpochNs + int64_t{index} * 500'000'000;
  frame.robot.body_in_world.translation().x() += lap_m * (index / n);
  frame.sensor_in_world = frame.robot.body_in_world * frame.sensor_in_body;
  return frame;
}

int Run(const BenchOptions& options) {
  const std::string dir = testing::MakeTempDir();
  const std::string port_file = dir + "/port";
  std::vector<std::string> args = {"--listen=127.0.0.1:0",
                                   "--port_file=" + port_file,
                                   "--store=rocksdb:" + dir + "/store",
                                   absl::StrCat("--cache_mb=", options.cache_mb),
                                   absl::StrCat("--ingest_workers=", options.ingest_workers),
                                   "--ingest_queue=64"};
  args.insert(args.end(), options.extra_server_flags.begin(), options.extra_server_flags.end());
  absl::StatusOr<testing::ChildProcess> server =
      testing::ChildProcess::Start(LOCUS_SERVER_PATH, args, dir + "/server.log");
  if (!server.ok()) {
    std::fprintf(stderr, "%s\n", std::string(server.status().message()).c_str());
    return 1;
  }
  absl::StatusOr<int> port = testing::WaitForPortFile(port_file, absl::Seconds(30));
  if (!port.ok()) {
    std::fprintf(stderr, "server did not start: %s\n",
                 testing::ReadFile(dir + "/server.log").c_str());
    return 1;
  }
  std::printf("server pid %d, RSS at start %.1f MB; store %s/store\n", server->pid(),
              RssKb(server->pid()) / 1024.0, dir.c_str());

  const auto sim_start = std::chrono::steady_clock::now();
  std::vector<core::RangeFrame> pool;
  {
    sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, 11);
    for (int i = 0; i < options.pool; ++i) pool.push_back(walk.NextFrame());
  }
  std::printf("simulated a pool of %d frames of %d x %d in %.1f s\n", options.pool,
              pool[0].scanner.rows, pool[0].scanner.cols,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - sim_start).count());

  auto client = client::TerrainMapClient::Connect(absl::StrCat("127.0.0.1:", *port));
  if (!client.ok() || !(*client)->WaitForReady(absl::Seconds(10)).ok()) {
    std::fprintf(stderr, "cannot connect\n");
    return 1;
  }

  const double server_cpu_at_start = bench::ProcCpuSeconds(server->pid());
  const double bench_cpu_at_start = bench::ProcCpuSeconds(getpid());
  std::atomic<int> next{0}, acked{0}, failed{0};
  std::mutex error_mutex;
  std::string first_error;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> streams;
  for (int s = 0; s < options.streams; ++s) {
    streams.emplace_back([&] {
      auto uploader = client::FrameUploader::Open(**client);
      if (!uploader.ok()) {
        ++failed;
        return;
      }
      for (int i = next++; i < options.frames; i = next++) {
        const absl::StatusOr<v1::FrameAck> ack = (*uploader)->SendAndWait(Retagged(pool, i));
        if (ack.ok()) {
          ++acked;
        } else {
          ++failed;
          std::lock_guard<std::mutex> lock(error_mutex);
          if (first_error.empty()) first_error = std::string(ack.status().message());
          if (!(*uploader)->is_open()) return;
        }
      }
      (*uploader)->Close().IgnoreError();
    });
  }

  double seconds_at_500 = 0.0;
  std::vector<int> checkpoints = {100, 500, 1000, 2000};
  if (options.frames != 2000) checkpoints.push_back(options.frames);
  std::size_t next_checkpoint = 0;
  while (next_checkpoint < checkpoints.size()) {
    const int done = acked.load() + failed.load();
    if (done >= checkpoints[next_checkpoint]) {
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (checkpoints[next_checkpoint] == 500) seconds_at_500 = seconds;
      std::printf(
          "after %5d frames: server RSS %6.1f MB (anonymous %6.1f MB), store on disk %7.1f MB, "
          "%5.1f s, %6.1f frames/s\n",
          done, RssKb(server->pid()) / 1024.0,
          bench::ProcStatusKb(server->pid(), "RssAnon") / 1024.0, BytesUnder(dir + "/store") / 1e6,
          seconds, done / seconds);
      std::fflush(stdout);
      ++next_checkpoint;
      continue;
    }
    if (done >= options.frames) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (std::thread& thread : streams) thread.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("ingested %d frames (%d failed) in %.2f s: %.1f frames/s overall", acked.load(),
              failed.load(), seconds, acked.load() / seconds);
  if (seconds_at_500 > 0.0 && options.frames > 500) {
    std::printf(", %.1f frames/s from frame 500 on",
                (options.frames - 500) / (seconds - seconds_at_500));
  }
  std::printf(" (%d streams, %d ingest workers, synced writes)\n", options.streams,
              options.ingest_workers);
  std::printf(
      "CPU per frame: server %.2f ms, this client %.2f ms (2 cores shared with the machine)\n",
      1e3 * (bench::ProcCpuSeconds(server->pid()) - server_cpu_at_start) / options.frames,
      1e3 * (bench::ProcCpuSeconds(getpid()) - bench_cpu_at_start) / options.frames);
  if (!first_error.empty()) std::printf("first error: %s\n", first_error.c_str());
  if (auto stats = (*client)->GetStats(); stats.ok()) {
    std::printf("server stats: %s\n", stats->ShortDebugString().c_str());
  }
  server->Signal(SIGTERM);
  const absl::StatusOr<int> exit_code = server->Wait(absl::Seconds(30));
  std::error_code error;
  std::filesystem::remove_all(dir, error);
  return failed.load() == 0 && exit_code.ok() && *exit_code == 0 ? 0 : 1;
}

}  // namespace
}  // namespace locus

int main(int argc, char** argv) { return locus::Run(locus::ParseArgs(argc, argv)); }
