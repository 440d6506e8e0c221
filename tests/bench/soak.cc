// locus_soak: the real locus-server (RocksDB store in a temp dir) under
// locus-load's open-loop foothold maps at a fixed rate while locus-bridge
// ingests simulated walks at several times the scanner's 2 Hz, for a bounded
// time. Prints the server's RSS every few seconds, the load's latency by
// interval (p50 / p99 / max by due time) and its status codes, the server's
// CPU time over the load (the figure to compare runs by on a shared
// machine), and a verdict: exit 0 when no request failed other than by
// intended shedding (RESOURCE_EXHAUSTED, counted apart), every bridge run
// delivered every frame, and RSS grew by at most --max_rss_growth_mb from
// the end of the warm-up (the first minute, or longer until the frames
// stored fill the server's cache of decoded frames; at most half the run)
// to the end; with --max_p99_growth,
// also when the last window's p99 is within that factor of the first's.
// Absolute timings are printed, never asserted (machines are shared and
// noisy): the one timing check is that ratio.
//
//   locus_soak [--duration_s 180] [--ingest_hz 8] [--map_rate 20]
//              [--concurrency 4] [--interval_s 30] [--max_rss_growth_mb 48]
//              [--cache_mb 256] [--max_p99_growth F] [--prefill_walks 1]
//              [--keep_dir DIR]
//
// From an empty store (one walk stored first), maps at the edge of the
// seen ground read more frames as walks over the same ground accumulate
// (frames that have an edge cell in view and cannot place it), and p99
// rises with the store's depth there; --prefill_walks 25 starts the load
// over a store 25 walks deep.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/walk.h"
#include "server/frame_cache.h"
#include "tests/bench/proc_status.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"

ABSL_FLAG(double, duration_s, 180.0, "Seconds of load (and of ingest alongside it)");
ABSL_FLAG(double, ingest_hz, 8.0, "Frames a second the bridge sends (the scanner makes 2)");
ABSL_FLAG(double, map_rate, 20.0, "Foothold map requests a second (open loop)");
ABSL_FLAG(int32_t, concurrency, 4, "Map requests in flight at most");
ABSL_FLAG(double, interval_s, 30.0, "Latency figures by window of this many seconds");
ABSL_FLAG(double, sample_s, 5.0, "Seconds between RSS samples");
ABSL_FLAG(double, max_rss_growth_mb, 48.0,
          "Fail when the server's RSS grows by more than this after the warm-up part");
ABSL_FLAG(int32_t, cache_mb, 256,
          "The server's --cache_mb: its RSS levels off once this cache of decoded frames fills");
ABSL_FLAG(double, max_p99_growth, 0.0,
          "Fail when the last full window's p99 exceeds this many times the first window's "
          "(0: printed, not asserted)");
ABSL_FLAG(std::string, keep_dir, "", "Keep the store and logs here instead of a temp dir");
ABSL_FLAG(int32_t, prefill_walks, 1,
          "Walks stored as fast as acked before the load starts (at least 1, so that the load "
          "finds seen ground); enough of them (25) put the store past the depth a map's budget "
          "reads and the cache holds, so that the first window is the server's steady state");

namespace locus::bench {
namespace {

using testing::ChildProcess;
using testing::ServerProcess;

constexpr int kStepsPerWalk = 40;

// The first "key": number of a JSON text, or -1.
double JsonNumber(const std::string& json, const std::string& key) {
  std::smatch match;
  if (!std::regex_search(json, match, std::regex(absl::StrCat("\"", key, "\": ([-0-9.eE+]+)")))) {
    return -1.0;
  }
  return std::stod(match[1]);
}

struct RssSample {
  double at_s = 0.0;
  long rss_kb = 0;
  long frames_stored = 0;  // acked by then, those stored before the load included
};

// Frames the server's cache of decoded frames holds (the simulator's
// scanner), once filled.
long CacheCapacityFrames(int cache_mb) {
  return static_cast<long>((std::size_t{1} << 20) * static_cast<std::size_t>(cache_mb) /
                           server::DecodedFrameBytes(sim::ScannerSimOptions{}.scanner));
}

// What the bridge delivered.
struct IngestTally {
  std::atomic<int> walks{0};
  std::atomic<int> failed_walks{0};
  std::atomic<long> frames_acked{0};
};

// The times of the soak's walks: each walk's frames 1/ingest_hz apart (as
// if acquired at the rate the bridge sends them), every frame of a walk
// newer than every frame of the walk before, none ahead of the server's
// clock. The walks stored before the load are dated back from its start,
// one after another.
class WalkClock {
 public:
  WalkClock(double ingest_hz, int prefill_walks)
      : step_period_ns_(std::llround(1e9 / ingest_hz)),
        last_ns_(absl::ToUnixNanos(absl::Now()) -
                 static_cast<int64_t>(prefill_walks) * kStepsPerWalk * step_period_ns_) {}

  int64_t step_period_ns() const { return step_period_ns_; }
  // acquired_ns of the next walk's first frame: right after the walk
  // before's last, or, for a walk sent at the scanner's pace (`now`), so
  // that its last frame is now, when that is later.
  int64_t NextWalkStartNs(bool now) {
    int64_t start_ns = last_ns_ + step_period_ns_;
    if (now) {
      start_ns = std::max(start_ns,
                          absl::ToUnixNanos(absl::Now()) - (kStepsPerWalk - 1) * step_period_ns_);
    }
    last_ns_ = start_ns + (kStepsPerWalk - 1) * step_period_ns_;
    return start_ns;
  }

 private:
  const int64_t step_period_ns_;
  int64_t last_ns_;
};

// One walk of kStepsPerWalk frames at `hz` (0: as fast as acked) under a
// fresh source id: a robot going over the same ground again, later.
void RunWalk(const std::string& address, double hz, WalkClock* clock, const std::string& dir,
             IngestTally* tally) {
  static const std::regex kSummary(R"(summary: \d+ frames, (\d+) acked)");
  const int walk = tally->walks.fetch_add(1) + 1;
  const int64_t start_time_ns = clock->NextWalkStartNs(/*now=*/hz > 0.0);
  const std::string log = absl::StrCat(dir, "/bridge-", walk, ".log");
  absl::StatusOr<int> code = testing::RunProgram(
      LOCUS_BRIDGE_PATH, {"--server",        address,
                          "--source",        "sim",
                          "--scenario",      "obstacle-course",
                          "--steps",         std::to_string(kStepsPerWalk),
                          "--noise-m",       "0.02",
                          "--seed",          "3",
                          "--source_id",     absl::StrCat("soak-", walk),
                          "--start_time_ns", absl::StrCat(start_time_ns),
                          "--step_period_s", absl::StrCat(clock->step_period_ns() * 1e-9),
                          "--rate_hz",       absl::StrCat(hz),
                          "--max_attempts",  "10"},
      log, absl::Seconds(600));
  const std::string printed = testing::ReadFile(log);
  std::smatch match;
  if (std::regex_search(printed, match, kSummary)) tally->frames_acked += std::stol(match[1]);
  if (!code.ok() || *code != 0) {
    ++tally->failed_walks;
    std::printf("bridge walk %d failed (exit %d):\n%s\n", walk, code.ok() ? *code : -1,
                printed.c_str());
  }
}

// The "start_s", "count", "errors", "p50", "p99", "max" of each interval of
// locus-load's JSON report, and its RESOURCE_EXHAUSTED count.
struct IntervalFigures {
  double start_s, count, errors, p50, p99, max, shed;
};
std::vector<IntervalFigures> Intervals(const std::string& json) {
  static const std::regex kInterval(
      R"re(\{"start_s": ([-0-9.eE+]+), "count": (\d+), "errors": (\d+), "p50": ([-0-9.eE+]+), "p99": ([-0-9.eE+]+), "max": ([-0-9.eE+]+), "status": (\{[^}]*\})\})re");
  std::vector<IntervalFigures> out;
  for (auto it = std::sregex_iterator(json.begin(), json.end(), kInterval);
       it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    out.push_back({std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4]),
                   std::stod(m[5]), std::stod(m[6]),
                   std::max(0.0, JsonNumber(m[7], "RESOURCE_EXHAUSTED"))});
  }
  return out;
}

// The p99 of the last window that ran its full length over the first
// window's: a ratio, so that a machine slow throughout passes and latency
// that grows with the frames stored does not. Windows are by due time; a
// last one with under half the requests of the one before is cut short (the
// run's length not a multiple of the window's), and the one before is taken.
double P99Growth(const std::vector<IntervalFigures>& windows) {
  if (windows.size() < 2 || windows.front().p99 <= 0) return 0.0;
  std::size_t last = windows.size() - 1;
  if (last > 1 && windows[last].count < 0.5 * windows[last - 1].count) --last;
  return windows[last].p99 / windows.front().p99;
}

long MedianKb(std::vector<long> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

int Main() {
  const double duration_s = absl::GetFlag(FLAGS_duration_s);
  const double ingest_hz = absl::GetFlag(FLAGS_ingest_hz);
  const double sample_s = absl::GetFlag(FLAGS_sample_s);
  if (!(ingest_hz > 0.0 && ingest_hz <= 1000.0)) {
    std::printf("locus_soak: --ingest_hz: must be in (0, 1000], got %g\n", ingest_hz);
    return 1;
  }
  std::string dir = absl::GetFlag(FLAGS_keep_dir);
  const bool keep = !dir.empty();
  if (keep) {
    std::filesystem::create_directories(dir);
  } else {
    dir = testing::MakeTempDir();
  }
  absl::StatusOr<ServerProcess> server =
      ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + dir + "/store", dir, dir + "/server.log",
                           {"--cache_mb", absl::StrCat(absl::GetFlag(FLAGS_cache_mb))});
  if (!server.ok()) {
    std::printf("locus_soak: %s\n", server.status().ToString().c_str());
    return 1;
  }
  // Walks before the load, so that it finds ground the frames see.
  IngestTally tally;
  const int prefill_walks = std::max(1, absl::GetFlag(FLAGS_prefill_walks));
  WalkClock clock(ingest_hz, prefill_walks);
  for (int walk = 0; walk < prefill_walks; ++walk) {
    RunWalk(server->address(), 0.0, &clock, dir, &tally);
  }
  const long prefilled_frames = tally.frames_acked.load();

  const std::string json_path = dir + "/load.json";
  absl::StatusOr<ChildProcess> load = ChildProcess::Start(
      LOCUS_LOAD_PATH,
      {"--server", server->address(), "--mix", "foothold", "--duration_s", absl::StrCat(duration_s),
       "--rate", absl::StrCat(absl::GetFlag(FLAGS_map_rate)), "--concurrency",
       absl::StrCat(absl::GetFlag(FLAGS_concurrency)), "--interval_s",
       absl::StrCat(absl::GetFlag(FLAGS_interval_s)), "--seed", "7", "--json", json_path},
      dir + "/load.log");
  if (!load.ok()) {
    std::printf("locus_soak: %s\n", load.status().ToString().c_str());
    return 1;
  }
  std::atomic<bool> stop{false};
  std::thread ingest([&] {
    while (!stop.load()) RunWalk(server->address(), ingest_hz, &clock, dir, &tally);
  });

  std::printf(
      "locus_soak: %.0f s, bridge at %.3g Hz (walks of %d frames), foothold maps at "
      "%.3g/s, concurrency %d; server pid %d, --cache_mb %d; %d walks (%ld frames) stored "
      "before\n",
      duration_s, ingest_hz, kStepsPerWalk, absl::GetFlag(FLAGS_map_rate),
      absl::GetFlag(FLAGS_concurrency), server->pid(), absl::GetFlag(FLAGS_cache_mb), prefill_walks,
      prefilled_frames);
  std::printf("   t s   RSS MB   frames acked\n");
  std::vector<RssSample> samples;
  const absl::Time start = absl::Now();
  std::optional<int> load_code;
  while (!load_code.has_value()) {
    absl::StatusOr<int> done = load->Wait(absl::Seconds(sample_s));
    if (done.ok()) load_code = *done;
    const double at_s = absl::ToDoubleSeconds(absl::Now() - start);
    const long rss_kb = ProcStatusKb(server->pid(), "VmRSS");
    samples.push_back({at_s, rss_kb, tally.frames_acked.load()});
    std::printf("  %5.0f %8.1f %14ld\n", at_s, rss_kb / 1024.0, tally.frames_acked.load());
    std::fflush(stdout);
    if (at_s > duration_s + 120) break;  // the load hangs: reported below
  }
  const double server_cpu_s = ProcCpuSeconds(server->pid());
  stop = true;
  ingest.join();
  const double ingest_s = absl::ToDoubleSeconds(absl::Now() - start);

  // Figures.
  const std::string json = testing::ReadFile(json_path);
  const double count = JsonNumber(json, "count"), errors = JsonNumber(json, "errors");
  const double shed = std::max(0.0, JsonNumber(json, "RESOURCE_EXHAUSTED"));
  const double unintended = errors - shed;
  std::printf(
      "\nfoothold maps by due time:\n    from s   count  shed  other errors   p50 ms"
      "    p99 ms    max ms\n");
  const std::vector<IntervalFigures> windows = Intervals(json);
  for (const IntervalFigures& w : windows) {
    std::printf("  %8.0f %7.0f %5.0f %13.0f %8.1f %9.1f %9.1f\n", w.start_s, w.count, w.shed,
                w.errors - w.shed, w.p50, w.p99, w.max);
  }
  const double p99_growth = P99Growth(windows);
  const double max_p99_growth = absl::GetFlag(FLAGS_max_p99_growth);
  // The warm-up: the first minute (half of a shorter run), or longer while
  // the cache of decoded frames is still filling (never past half the run).
  const double warmup_s = std::min(60.0, duration_s / 2);
  const long cache_frames = CacheCapacityFrames(absl::GetFlag(FLAGS_cache_mb));
  double warmed_s = duration_s / 2;  // when the cache never fills
  for (const RssSample& s : samples) {
    if (s.frames_stored < cache_frames) continue;
    warmed_s = std::min(duration_s / 2, std::max(warmup_s, s.at_s));  // the first sample filled
    break;
  }
  std::vector<long> early, late;
  for (const RssSample& s : samples) {
    if (s.at_s <= warmed_s) early.push_back(s.rss_kb);
    if (s.at_s >= ingest_s - warmup_s) late.push_back(s.rss_kb);
  }
  long peak_kb = 0;
  for (const RssSample& s : samples) peak_kb = std::max(peak_kb, s.rss_kb);
  // After the warm-up: the last early sample (caches and memtables filled).
  const long after_warmup_kb = early.empty() ? 0 : early.back();
  const double growth_mb = (MedianKb(late) - after_warmup_kb) / 1024.0;
  std::printf(
      "\nmaps: %.0f requests, %.0f shed (RESOURCE_EXHAUSTED), %.0f other errors "
      "(load exit %d)\n",
      count, shed, unintended, load_code.value_or(-1));
  std::printf("ingest: %ld frames acked in %.0f s = %.2f frames/s, %d walks, %d failed\n",
              tally.frames_acked.load(), ingest_s, tally.frames_acked.load() / ingest_s,
              tally.walks.load(), tally.failed_walks.load());
  std::printf(
      "server RSS: %.1f MB at %.0f s, median %.1f MB over the last %.0f s, peak %.1f MB: "
      "growth %.1f MB (at most %.0f)\n",
      after_warmup_kb / 1024.0, warmed_s, MedianKb(late) / 1024.0, warmup_s, peak_kb / 1024.0,
      growth_mb, absl::GetFlag(FLAGS_max_rss_growth_mb));

  std::printf(
      "server CPU: %.1f s over the load (%.2f cores), %.2f ms a map with its share of ingest\n",
      server_cpu_s, server_cpu_s / std::max(1.0, ingest_s),
      count > 0 ? 1e3 * server_cpu_s / count : 0.0);
  std::printf("p99: last full window %.2f x the first's (at most %s)\n", p99_growth,
              max_p99_growth > 0 ? absl::StrCat(max_p99_growth).c_str() : "not asserted");

  const absl::StatusOr<int> stopped = server->Stop();
  const bool ok = load_code == 0 && count > 0 && unintended == 0 && tally.failed_walks == 0 &&
                  stopped.ok() && *stopped == 0 &&
                  growth_mb <= absl::GetFlag(FLAGS_max_rss_growth_mb) &&
                  (max_p99_growth <= 0 || p99_growth <= max_p99_growth);
  std::printf("%s\n", ok ? "soak: OK" : "soak: FAILED");
  if (!ok) std::printf("(logs in %s)\n", dir.c_str());
  if (ok && !keep) std::filesystem::remove_all(dir);
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace locus::bench

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  return locus::bench::Main();
}
