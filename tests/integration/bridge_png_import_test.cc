// PNG directory import through the real programs: a data set generated from
// the simulator (16-bit PNG range and reflectance images, frames.csv),
// imported by locus-bridge --source png into a fresh server, gives the map
// of the same frames streamed directly by --source sim.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/bridge/png_dataset.h"
#include "sensor_bridge/sim/terrains.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/integration/bridge_sources_fixture.h"
#include "tests/integration/walk_maps.h"

namespace locus::testing {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

constexpr int kSteps = 5;
constexpr uint64_t kSeed = 7;
constexpr char kSourceId[] = "sim-obstacle-course-s7";

TEST_F(BridgeSourcesTest, APngDataSetOfSimulatedFramesImportsToTheMapOfTheFramesStreamedDirectly) {
  const std::string set = dir_ + "/walk-set";
  {
    auto writer = bridge::PngDatasetWriter::Create(set, 6);
    ASSERT_THAT(writer, IsOk());
    sim::SimulatedWalk walk =
        sim::MakeScenarioWalk(sim::Scenario::kObstacleCourse, 0.02, kSeed, kSourceId);
    for (int i = 0; i < kSteps; ++i) ASSERT_THAT((*writer)->Append(walk.NextFrame()), IsOk());
  }
  const std::string direct = StartServer("direct");
  const std::string imported = StartServer("imported");
  ASSERT_FALSE(direct.empty());
  ASSERT_FALSE(imported.empty());
  ASSERT_EQ(
      RunBridge(direct, {"--source", "sim", "--scenario", "obstacle-course", "--steps",
                         absl::StrCat(kSteps), "--noise-m", "0.02", "--seed", absl::StrCat(kSeed)}),
      0);
  ASSERT_EQ(RunBridge(imported, {"--source", "png", "--dir", set, "--source-id", kSourceId}), 0);
  EXPECT_EQ(FramesStored(imported), kSteps);

  absl::StatusOr<core::ElevationMap> expected = MapOf(direct, GroundAheadOfTheWalk());
  absl::StatusOr<core::ElevationMap> map = MapOf(imported, GroundAheadOfTheWalk());
  ASSERT_THAT(expected, IsOk());
  ASSERT_THAT(map, IsOk());
  EXPECT_GT(map->stats.cells_known, map->grid.size() / 2);
  EXPECT_EQ(map->stats.images_examined, kSteps);
  // The file holds the body pose and the calibration; the bridge composes
  // sensor_in_world from them, which can differ from the simulator's own
  // product in the last bits (the server would take such a frame for another
  // one under the same key). The map is the same: every label, and every
  // value within a micrometre (bit for bit when the poses compose alike).
  EXPECT_EQ(map->label, expected->label);
  double largest = 0.0;
  for (std::size_t i = 0; i < map->grid.size(); ++i) {
    if (map->LabelAt(i) == core::CellLabel::kUnknown) continue;
    for (std::vector<float> core::ElevationMap::*layer :
         {&core::ElevationMap::elevation_m, &core::ElevationMap::stddev_m,
          &core::ElevationMap::upper_bound_m}) {
      const float a = ((*map).*layer)[i];
      const float b = ((*expected).*layer)[i];
      if (std::isnan(a) && std::isnan(b)) continue;
      largest = std::max(largest, static_cast<double>(std::abs(a - b)));
    }
  }
  std::printf(
      "png import: %ld KNOWN cells, largest difference from the direct map %.3g m, "
      "bit for bit: %s\n",
      static_cast<long>(map->stats.cells_known), largest,
      SameMapBitForBit(*map, *expected) ? "yes" : "no");
  EXPECT_LE(largest, 1e-6);
}

TEST_F(BridgeSourcesTest, APngDataSetWithABadLineOrImageIsRefusedNamingTheLineAndColumn) {
  const std::string server = StartServer("store");
  ASSERT_FALSE(server.empty());
  const std::string set = dir_ + "/bad-set";
  {
    auto writer = bridge::PngDatasetWriter::Create(set, 6);
    ASSERT_THAT(writer, IsOk());
    sim::SimulatedWalk walk = sim::MakeScenarioWalk(sim::Scenario::kField, 0.0, 1, "x");
    ASSERT_THAT((*writer)->Append(walk.NextFrame()), IsOk());
  }
  const std::string csv = set + "/frames.csv";
  const std::string text = ReadFile(csv);
  const std::size_t header_end = text.find('\n') + 1;
  const std::string header = text.substr(0, header_end);
  const std::string line = text.substr(header_end);  // frame 1's, "1,..."
  // Line 3: frame_id "x".
  std::ofstream(csv, std::ios::app) << "x" << line.substr(1);
  EXPECT_EQ(RunBridge(server, {"--source", "png", "--dir", set}), 1);
  // The bridge's failure is a log event, which escapes the quotes.
  EXPECT_THAT(ReadFile(log_),
              ContainsRegex(csv + R"(:3: column frame_id: \\?"x\\?" is not an integer)"));
  EXPECT_EQ(FramesStored(server), 1);  // the line before the bad one
  // Line 2: frame 2 naming a range image that is not there.
  const std::size_t image = line.find("range/");
  std::ofstream(csv) << header << "2" << line.substr(1, image - 1) << "nowhere/"
                     << line.substr(image + 6);
  EXPECT_EQ(RunBridge(server, {"--source", "png", "--dir", set}), 1);
  EXPECT_THAT(ReadFile(log_), HasSubstr(csv + ":2: cannot read " + set + "/nowhere/000001.png"));
  EXPECT_EQ(RunBridge(server, {"--source", "png", "--dir", dir_ + "/none"}), 1);
  EXPECT_THAT(ReadFile(log_), HasSubstr("frames.csv: no pose file"));
}

}  // namespace
}  // namespace locus::testing
