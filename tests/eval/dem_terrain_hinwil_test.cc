// swiss_hinwil_2m.tif (../shared/data) read as declared for the evaluation:
// 2 m pixels as 0.2 m, heights x 0.1, the start 20 m west of the centre.

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/dem_terrain.h"
#include "tests/support/status_matchers.h"

namespace locus::sim {
namespace {

using ::locus::testing::IsOk;

TEST(DemTerrainHinwil, LoadsAtTheDeclaredRescaleWithTheStartOnTheTerrain) {
  DemTerrainOptions options;
  options.pixel_size_m = 0.2;
  options.vertical_scale = 0.1;
  options.centre_offset_m = Eigen::Vector2d(20.0, 0.0);
  const std::string path = std::string(LOCUS_SHARED_DATA_DIR) + "/dem/swiss_hinwil_2m.tif";
  absl::StatusOr<HeightField> terrain = LoadDemTerrain(path, options);
  ASSERT_THAT(terrain, IsOk());
  EXPECT_EQ(terrain->rows(), 333);
  EXPECT_EQ(terrain->cols(), 424);
  EXPECT_DOUBLE_EQ(terrain->resolution_m(), 0.2);
  // The README: z 533-567 m, so about 3.4 m of relief at 1:10.
  EXPECT_NEAR(terrain->max_height_m() - terrain->min_height_m(), 3.4, 0.3);
  EXPECT_NEAR(terrain->HeightAt(0.0, 0.0), 0.0, 1e-5);
  // A 20 m walk heading +x from the origin stays on the terrain, 6 m either side.
  EXPECT_TRUE(terrain->Contains(-2.0, -6.0));
  EXPECT_TRUE(terrain->Contains(30.0, 6.0));
}

}  // namespace
}  // namespace locus::sim
