// Ingest and maps share the cores: the map threads run niced
// (ServerOptions::map_nice), so rovers streaming at their scanner's rate are
// stored and acked on time however many maps are asked for.

#include <sys/resource.h>

#include <algorithm>
#include <memory>
#include <set>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/locus_server.h"
#include "tests/server/rover_fleet.h"
#include "tests/server/server_test_util.h"
#include "tests/server/test_frames.h"
#include "tests/support/status_matchers.h"

namespace locus::server {
namespace {

using ::locus::testing::IsOk;
using testing::ThreadNice;

std::unique_ptr<LocusServer> StartServer(int map_workers, int map_nice) {
  ServerOptions options;
  options.listen_address = "";
  options.store_spec = "memory";
  options.map_workers = map_workers;
  options.map_nice = map_nice;
  absl::StatusOr<std::unique_ptr<LocusServer>> server = LocusServer::Start(options);
  EXPECT_THAT(server, IsOk());
  return server.ok() ? *std::move(server) : nullptr;
}

// A frame in view of the MapLoad's request.
void SeedTheMappedGround(LocusServer& server) {
  std::unique_ptr<v1::TerrainMapService::Stub> stub =
      v1::TerrainMapService::NewStub(server.InProcessChannel());
  const testing::StreamResult streamed = testing::StreamAll(
      *stub, {testing::MakePlaneFrameProto({.source_id = "seed", .rows = 128, .cols = 128})});
  ASSERT_TRUE(streamed.status.ok()) << streamed.status.error_message();
}

TEST(IngestUnderMapLoad, MapThreadsRunNicedAndNoOtherThreadDoes) {
  // Under `nice ctest` the whole process starts niced: the map threads go
  // 19 lower from there, at most to 19.
  const int process_nice = getpriority(PRIO_PROCESS, 0);
  std::unique_ptr<LocusServer> server = StartServer(/*map_workers=*/3, /*map_nice=*/19);
  ASSERT_NE(server, nullptr);
  SeedTheMappedGround(*server);
  {
    // Maps answered from the map threads: a thread gRPC started from one of
    // them would inherit its nice value, and could then run ingest callbacks.
    testing::MapLoad load(server->InProcessChannel(), testing::FineFrontSquareMapRequest(), 8);
    testing::RoverFleetResult fleet = testing::RunRoverFleet(
        server->InProcessChannel(), {.rovers = 2, .rate_hz = 20, .frames_per_rover = 10});
    load.Stop();
    EXPECT_GT(load.served(), 0u);
    EXPECT_EQ(fleet.frames_acked_ok, fleet.frames_due) << absl::StrJoin(fleet.errors, "\n");
  }
  // A thread starts with its creator's name and nice value: a fourth
  // "locus-map-" thread would be one a map thread started (OpenCV's or
  // gRPC's pool), niced too; any other thread niced would be one of those
  // renamed. Ingest threads and what they start keep the process's priority.
  int map_threads = 0;
  std::set<std::string> ingest_threads;
  for (const ThreadNice& thread : testing::ThreadsOfThisProcess()) {
    if (absl::StartsWith(thread.name, "locus-map-")) {
      ++map_threads;
      EXPECT_EQ(thread.nice, std::min(process_nice + 19, 19)) << thread.name;
    } else {
      if (absl::StartsWith(thread.name, "locus-ingest-")) ingest_threads.insert(thread.name);
      EXPECT_EQ(thread.nice, process_nice) << thread.name;
    }
  }
  EXPECT_EQ(map_threads, 3);
  EXPECT_EQ(ingest_threads.size(), static_cast<std::size_t>(server->options().ingest_workers));
}

TEST(IngestUnderMapLoad, MapNiceOutsideZeroToNineteenIsRefusedNamingTheFlag) {
  for (int nice : {-1, 20}) {
    ServerOptions options;
    options.listen_address = "";
    options.store_spec = "memory";
    options.map_nice = nice;
    EXPECT_THAT(LocusServer::Start(options).status(),
                ::locus::testing::StatusIs(absl::StatusCode::kInvalidArgument,
                                           ::testing::HasSubstr("--map_nice")));
  }
}

// The bound, generous for a shared 2-core machine: every frame acked within
// two frame periods (1 s at 2 Hz) of its due time, so no rover ever has more
// than 2 frames due and unacked; a server that cannot keep up grows either
// without bound. The map load keeps 8 map threads busy (4 per core here, 16
// callers), more CPU than the default map pool (one thread per core) can
// ever ask for; admission keeps whatever else is asked waiting or refused.
// Without the policy (map_nice 0) this load holds acks back for seconds:
// `locus_ingest_fairness_bench --map_workers=8` prints both side by side.
constexpr int kMaxBacklogPerRover = 2;
constexpr double kRateHz = 2.0;
constexpr int kRovers = 4;
constexpr int kLoadMapWorkers = 8;

void ExpectIngestKeepsUp(int map_nice) {
  std::unique_ptr<LocusServer> server = StartServer(kLoadMapWorkers, map_nice);
  ASSERT_NE(server, nullptr);
  SeedTheMappedGround(*server);
  testing::MapLoad load(server->InProcessChannel(), testing::FineFrontSquareMapRequest(),
                        2 * kLoadMapWorkers);
  const testing::RoverFleetResult fleet = testing::RunRoverFleet(
      server->InProcessChannel(), {.rovers = kRovers, .rate_hz = kRateHz, .frames_per_rover = 20});
  const uint64_t maps = load.served();
  const int busy = server->map_pool().running() + server->map_pool().queued();
  load.Stop();
  EXPECT_GT(maps, 0u);
  // Maps running or waiting as the rovers end (a worker between two maps,
  // a caller between a reply and its next request make it vary).
  EXPECT_GE(busy, kLoadMapWorkers / 2) << "the map load must keep the map threads busy";
  EXPECT_EQ(fleet.frames_acked_ok, fleet.frames_due) << absl::StrJoin(fleet.errors, "\n");
  const std::string figures =
      absl::StrCat("ack latency p50 ", testing::Quantile(fleet.ack_latency_ms, 0.5), " ms, p99 ",
                   testing::Quantile(fleet.ack_latency_ms, 0.99), " ms, max ",
                   testing::Quantile(fleet.ack_latency_ms, 1.0), " ms; ", maps, " maps served");
  EXPECT_LE(fleet.max_backlog, kMaxBacklogPerRover) << figures;
  EXPECT_LE(testing::Quantile(fleet.ack_latency_ms, 1.0), kMaxBacklogPerRover * 1000.0 / kRateHz)
      << figures;
}

TEST(IngestUnderMapLoad, ScannerRateIngestKeepsUpWhileMapsSaturateEveryMapThread) {
  ExpectIngestKeepsUp(ServerOptions{}.map_nice);
}

}  // namespace
}  // namespace locus::server
