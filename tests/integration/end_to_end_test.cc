// The whole system as a user runs it: the real locus-server process on a
// loopback port with a RocksDB store in a temp dir, the real locus-bridge on
// the simulator, the real client library and locus-console.

#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/terrain_map_client.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "sensor_bridge/sim/terrains.h"
#include "tests/integration/child_process.h"
#include "tests/integration/server_process.h"
#include "tests/integration/walk_maps.h"
#include "tests/support/geotiff_cells.h"
#include "tests/support/status_matchers.h"
#include "tests/support/terrain_truth.h"

namespace locus {
namespace {

using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;
using ::locus::testing::RunProgram;
using ::testing::HasSubstr;

constexpr uint64_t kSeed = 11;
constexpr int kSteps = 8;
// What locus-console writes to redraw a terminal view in place.
constexpr char kTerminalRedrawForTest[] = "\x1b[H\x1b[2J";

class EndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/programs.log";
  }
  void TearDown() override {
    server_.reset();
    // A failed run keeps its store and logs for a look.
    testing::KeepForALookIfFailed(dir_, log_, HasFailure());
  }

  // Starts locus-server on 127.0.0.1:0 over the store in dir_; its address.
  std::string StartServer() {
    auto server =
        testing::ServerProcess::Start(LOCUS_SERVER_PATH, "rocksdb:" + dir_ + "/store", dir_, log_);
    EXPECT_THAT(server, IsOk());
    if (!server.ok()) return "";
    server_.emplace(std::move(*server));
    return server_->address();
  }

  void StopServer() {
    auto code = server_->Stop();
    EXPECT_THAT(code, IsOk());
    if (code.ok()) {
      EXPECT_EQ(*code, 0);
    }
    server_.reset();
  }

  // kill -9: no shutdown, no flush; only what the store made durable
  // survives.
  void KillServer() {
    EXPECT_THAT(server_->Kill(), IsOk());
    server_.reset();
  }

  int RunBridge(const std::string& address) {
    auto code = RunProgram(
        LOCUS_BRIDGE_PATH,
        {"--server", address, "--source", "sim", "--scenario", "obstacle-course", "--steps",
         std::to_string(kSteps), "--noise-m", "0", "--seed", std::to_string(kSeed)},
        log_, absl::Seconds(120));
    EXPECT_THAT(code, IsOk());
    return code.ok() ? *code : -1;
  }

  std::string dir_;
  std::string log_;
  std::optional<testing::ServerProcess> server_;
};

TEST_F(EndToEnd, SimulatedWalkThroughBridgeAndServerGivesAccurateMapThatSurvivesKillNine) {
  const std::string address = StartServer();
  ASSERT_FALSE(address.empty());
  ASSERT_EQ(RunBridge(address), 0);

  auto client = client::TerrainMapClient::Connect(address);
  ASSERT_THAT(client, IsOk());
  ASSERT_THAT((*client)->WaitForReady(absl::Seconds(10)), IsOk());
  auto stats = (*client)->GetStats();
  ASSERT_THAT(stats, IsOk());
  EXPECT_EQ(stats->frames_stored(), kSteps);

  auto reply = (*client)->GetElevationMap(testing::GroundAheadOfTheWalk(), absl::Seconds(60));
  ASSERT_THAT(reply, IsOk());
  const core::ElevationMap& map = reply->map;
  EXPECT_EQ(reply->reference_frame, v1::REFERENCE_FRAME_WORLD);
  EXPECT_EQ(map.grid.cols, 170);
  EXPECT_EQ(map.grid.rows, 80);
  EXPECT_EQ(map.stats.images_examined, kSteps);
  const sim::HeightField terrain = sim::MakeScenarioTerrain(sim::Scenario::kObstacleCourse, kSeed);
  const testing::KnownCellScore score = testing::ScoreKnownCells(
      map, [&terrain](double x, double y) { return terrain.HeightAt(x, y); }, 0.10);
  std::printf(
      "end to end: %ld KNOWN cells scored, RMS %.4f m (%ld near discontinuities excluded)\n",
      static_cast<long>(score.scored), score.rms_m, static_cast<long>(score.excluded));
  EXPECT_GT(score.scored, 0.6 * map.grid.size());
  EXPECT_LE(score.rms_m, 0.03);

  // Re-sending the whole walk is harmless: nothing new is stored.
  ASSERT_EQ(RunBridge(address), 0);
  stats = (*client)->GetStats();
  ASSERT_THAT(stats, IsOk());
  EXPECT_EQ(stats->frames_stored(), kSteps);

  // The console writes a PNG a user can open and the map's JSON.
  const std::string png = dir_ + "/map.png", json = dir_ + "/map.json";
  auto console =
      RunProgram(LOCUS_CONSOLE_PATH,
                 {"map", "--server", address, "--frame", "world", "--polygon",
                  "1.5,-2;10,-2;10,2;1.5,2", "--resolution", "0.05", "--png", png, "--json", json},
                 log_, absl::Seconds(60));
  ASSERT_THAT(console, IsOk());
  EXPECT_EQ(*console, 0);
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  EXPECT_FALSE(image.empty());
  EXPECT_THAT(testing::ReadFile(json), HasSubstr(absl::StrCat(map.stats.cells_known)));

  // After kill -9 and a restart on the same store, every acked frame is
  // there and the same request gives the same map.
  client->reset();
  KillServer();
  const std::string restarted = StartServer();
  ASSERT_FALSE(restarted.empty());
  auto again_client = client::TerrainMapClient::Connect(restarted);
  ASSERT_THAT(again_client, IsOk());
  ASSERT_THAT((*again_client)->WaitForReady(absl::Seconds(10)), IsOk());
  auto again = (*again_client)->GetElevationMap(testing::GroundAheadOfTheWalk(), absl::Seconds(60));
  ASSERT_THAT(again, IsOk());
  EXPECT_EQ(again->map.stats.images_examined, kSteps);
  EXPECT_EQ(again->map.label, map.label);
  ASSERT_EQ(again->map.elevation_m.size(), map.elevation_m.size());
  for (std::size_t i = 0; i < map.elevation_m.size(); ++i) {
    if (map.LabelAt(i) == core::CellLabel::kKnown) {
      ASSERT_EQ(again->map.elevation_m[i], map.elevation_m[i]);
    }
  }
  StopServer();
}

TEST_F(EndToEnd, ConsoleWatchRewritesItsPictureAsTheBridgeStreamsThenExitsAfterCount) {
  const std::string address = StartServer();
  ASSERT_FALSE(address.empty());
  // Subscribed before any frame: the first map comes with the first frame,
  // the next with the frames after it.
  const std::string png = dir_ + "/watch.png", json = dir_ + "/watch.json";
  const std::string console_log = dir_ + "/console.log";
  auto console = ChildProcess::Start(
      LOCUS_CONSOLE_PATH,
      {"watch", "--server", address, "--frame", "world", "--polygon", "1.5,-2;10,-2;10,2;1.5,2",
       "--resolution", "0.05", "--png", png, "--json", json, "--count", "2"},
      console_log);
  ASSERT_THAT(console, IsOk());
  const absl::Time deadline = absl::Now() + absl::Seconds(30);
  while (testing::ReadFile(console_log).find("watching") == std::string::npos &&
         absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(20));
  }
  ASSERT_THAT(testing::ReadFile(console_log), HasSubstr("watching"));

  EXPECT_EQ(RunBridge(address), 0);
  auto code = console->Wait(absl::Seconds(60));
  ASSERT_THAT(code, IsOk());
  EXPECT_EQ(*code, 0);
  const std::string printed = testing::ReadFile(console_log);
  EXPECT_THAT(printed, HasSubstr("[1] map 80x170 cells"));
  EXPECT_THAT(printed, HasSubstr("[2] map 80x170 cells"));
  EXPECT_FALSE(cv::imread(png, cv::IMREAD_COLOR).empty());
  EXPECT_THAT(testing::ReadFile(json), HasSubstr("REFERENCE_FRAME_WORLD"));
  EXPECT_FALSE(std::filesystem::exists(png + ".tmp"));
  StopServer();
  if (HasFailure()) std::printf("console output:\n%s\n", printed.c_str());
}

TEST_F(EndToEnd, BadRequestsGetInvalidArgumentNamingTheFieldAndServerKeepsServing) {
  const std::string address = StartServer();
  ASSERT_FALSE(address.empty());
  auto client = client::TerrainMapClient::Connect(address);
  ASSERT_THAT(client, IsOk());
  ASSERT_THAT((*client)->WaitForReady(absl::Seconds(10)), IsOk());

  v1::MapRequest two_vertices = testing::GroundAheadOfTheWalk();
  two_vertices.mutable_polygon()->DeleteSubrange(2, 2);
  EXPECT_THAT((*client)->GetElevationMap(two_vertices, absl::Seconds(10)),
              testing::StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("polygon")));
  v1::MapRequest zero_resolution = testing::GroundAheadOfTheWalk();
  zero_resolution.set_resolution_m(0.0);
  EXPECT_THAT((*client)->GetElevationMap(zero_resolution, absl::Seconds(10)),
              testing::StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("resolution_m")));
  // Still serving: a valid request on the empty store is answered.
  auto empty = (*client)->GetElevationMap(testing::GroundAheadOfTheWalk(), absl::Seconds(10));
  ASSERT_THAT(empty, IsOk());
  EXPECT_EQ(empty->map.stats.cells_known, 0);
  StopServer();
}

TEST_F(EndToEnd, ConsoleGeoTiffHoldsEveryCellOfTheServersMapWhereGisToolsPlaceIt) {
  const std::string address = StartServer();
  ASSERT_FALSE(address.empty());
  ASSERT_EQ(RunBridge(address), 0);
  auto client = client::TerrainMapClient::Connect(address);
  ASSERT_THAT(client, IsOk());
  auto reply = (*client)->GetElevationMap(testing::GroundAheadOfTheWalk(), absl::Seconds(60));
  ASSERT_THAT(reply, IsOk());
  ASSERT_GT(reply->map.stats.cells_known, 0);
  ASSERT_GT(reply->map.stats.cells_occluded, 0);

  // UTM zone 32N, the world frame's origin somewhere near Zurich.
  const Eigen::Vector3d world_origin_m(465123.5, 5247321.25, 412.0);
  const std::string tif = dir_ + "/map.tif";
  auto console = RunProgram(LOCUS_CONSOLE_PATH,
                            {"map", "--server", address, "--frame", "world", "--polygon",
                             "1.5,-2;10,-2;10,2;1.5,2", "--resolution", "0.05", "--geotiff", tif,
                             "--epsg", "32632", "--world-origin", "465123.5,5247321.25,412"},
                            log_, absl::Seconds(60));
  ASSERT_THAT(console, IsOk());
  EXPECT_EQ(*console, 0);
  auto file = testing::OpenGeoTiff(tif);
  ASSERT_NE(file, nullptr);
  testing::ExpectEveryCellAtItsPlace(*file, reply->map, world_origin_m);
  ASSERT_NE(file->GetSpatialRef(), nullptr);
  EXPECT_STREQ(file->GetSpatialRef()->GetAuthorityCode(nullptr), "32632");

  // A body-frame map cannot be placed on the Earth: a usage error naming the flag.
  auto refused = RunProgram(
      LOCUS_CONSOLE_PATH,
      {"map", "--server", address, "--frame", "body", "--polygon", "1.5,-2;10,-2;10,2;1.5,2",
       "--resolution", "0.05", "--geotiff", dir_ + "/body.tif", "--epsg", "32632"},
      log_, absl::Seconds(60));
  ASSERT_THAT(refused, IsOk());
  EXPECT_EQ(*refused, 2);
  EXPECT_THAT(testing::ReadFile(log_), HasSubstr("--epsg: 32632"));
  StopServer();
}

TEST_F(EndToEnd, ConsoleStatsSubimagesAndTerminalWatchShowTheServersState) {
  const std::string address = StartServer();
  ASSERT_FALSE(address.empty());
  ASSERT_EQ(RunBridge(address), 0);
  const std::string console_log = dir_ + "/console.log";

  const std::string stats_json = dir_ + "/stats.json";
  auto stats = RunProgram(LOCUS_CONSOLE_PATH,
                          {"stats", "--server", address, "--interval-s", "0", "--json", stats_json},
                          console_log, absl::Seconds(30));
  ASSERT_THAT(stats, IsOk());
  EXPECT_EQ(*stats, 0);
  const std::string table = testing::ReadFile(console_log);
  EXPECT_THAT(table, ::testing::ContainsRegex(absl::StrCat("frames stored +", kSteps, "\n")));
  EXPECT_THAT(table, ::testing::ContainsRegex("server version +[0-9]+\\.[0-9]+\\.[0-9]+ \\(git "));
  EXPECT_THAT(table, ::testing::ContainsRegex(absl::StrCat("frames held +", kSteps, "\n")));
  EXPECT_THAT(table, ::testing::ContainsRegex("map queue +0 waiting of [0-9]+, 0 running, 0 shed"));
  v1::Stats from_json;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(testing::ReadFile(stats_json), &from_json).ok())
      << testing::ReadFile(stats_json);
  EXPECT_EQ(from_json.frames_stored(), uint64_t{kSteps});
  EXPECT_GT(from_json.uptime_s(), 0.0);
  EXPECT_GT(from_json.map_queue_capacity(), 0u);

  const std::string png = dir_ + "/subimages.png";
  auto subimages =
      RunProgram(LOCUS_CONSOLE_PATH,
                 {"subimages", "--server", address, "--polygon", "3,-0.5;4,-0.5;4,0.5;3,0.5",
                  "--band", "-1,1", "--max-images", "2", "--png", png},
                 console_log, absl::Seconds(30));
  ASSERT_THAT(subimages, IsOk());
  EXPECT_EQ(*subimages, 0);
  const cv::Mat picture = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(picture.empty());
  EXPECT_GE(picture.cols, 2 * 256);  // two panels
  EXPECT_THAT(
      testing::ReadFile(console_log),
      ::testing::ContainsRegex("frame [0-9]+: rows [0-9]+\\+[0-9]+, cols [0-9]+\\+[0-9]+ of "
                               "256x256"));

  auto watch =
      RunProgram(LOCUS_CONSOLE_PATH,
                 {"watch", "--server", address, "--frame", "world", "--polygon",
                  "1.5,-2;10,-2;10,2;1.5,2", "--resolution", "0.1", "--terminal", "--count", "1"},
                 console_log, absl::Seconds(30));
  ASSERT_THAT(watch, IsOk());
  EXPECT_EQ(*watch, 0);
  const std::string printed = testing::ReadFile(console_log);
  EXPECT_THAT(printed, HasSubstr(kTerminalRedrawForTest));
  EXPECT_THAT(printed, HasSubstr("\x1b[38;2;"));
  EXPECT_THAT(printed, HasSubstr("maps built"));
  EXPECT_THAT(printed, HasSubstr("[1] map 40x85 cells"));
  StopServer();
}

}  // namespace
}  // namespace locus
