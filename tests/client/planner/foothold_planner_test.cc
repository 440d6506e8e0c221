// The foothold search on generated terrain: it never puts a foot over or
// near cells the map does not know, keeps to the slope and roughness
// limits, measures them as the terrain has them, and prefers the least
// height change.

#include "client/planner/foothold_planner.h"

#include <cmath>
#include <numbers>
#include <random>

#include "gtest/gtest.h"
#include "tests/client/planner/generated_map.h"

namespace locus::planner {
namespace {

using testing::SampledMap;
using testing::SetUnseen;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kRes = 0.05;
// A 2 m x 2 m map about the origin; the reach is its middle 1 m x 1 m.
const Eigen::Vector2d kOrigin(-1.0, -1.0);
constexpr int kCells = 40;
const Eigen::Vector2d kReachMin(-0.5, -0.5);
const Eigen::Vector2d kReachMax(0.5, 0.5);

FootholdSearch Search(const core::ElevationMap& map, const Eigen::Vector3d& current_foot,
                      const FootholdLimits& limits = {}) {
  return SearchFoothold(map, kReachMin, kReachMax, current_foot, Eigen::Vector2d::Zero(), limits);
}

int Accepted(const FootholdSearch& search) {
  return search.verdict_counts[static_cast<int>(Verdict::kAccepted)];
}

TEST(FootholdPlanner, FlatGroundGivesTheNominalPlaceLevelAndSmooth) {
  const auto map = SampledMap(kOrigin, kRes, kCells, kCells, [](double, double) { return 0.2; });
  const FootholdSearch search = Search(map, Eigen::Vector3d(0.0, 0.0, 0.2));
  // Centres in [-0.5, 0.5]: 20 x 20 cells.
  EXPECT_EQ(search.candidates.size(), 400u);
  EXPECT_EQ(Accepted(search), 400);
  const Candidate* chosen = search.chosen();
  ASSERT_NE(chosen, nullptr);
  EXPECT_LT(chosen->xy_m.norm(), 0.5 * kRes * std::sqrt(2.0) + 1e-9);
  EXPECT_NEAR(chosen->disc.height_m, 0.2, 1e-6);
  EXPECT_NEAR(chosen->disc.slope_rad, 0.0, 1e-6);
  EXPECT_NEAR(chosen->disc.roughness_m, 0.0, 1e-6);
  // A 30 cm foot on 5 cm cells touches 45: the 7 x 7 block less its corners.
  EXPECT_EQ(chosen->disc.cells, 45);
}

TEST(FootholdPlanner, NeverPutsAFootOverOrNearCellsTheMapDoesNotKnow) {
  const FootholdLimits limits;
  const double keep_out = 0.5 * limits.foot_diameter_m + limits.clearance_m;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    auto map = SampledMap(kOrigin, kRes, kCells, kCells,
                          [](double x, double y) { return 0.05 * std::sin(x) + 0.03 * y; });
    std::mt19937_64 random(seed);
    std::uniform_int_distribution<int> cell(0, kCells - 1);
    for (int k = 0; k < 12; ++k) {  // unseen blotches of 3 x 3 cells
      const int r = cell(random), c = cell(random);
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          if (r + dr < 0 || r + dr >= kCells || c + dc < 0 || c + dc >= kCells) continue;
          SetUnseen(map, map.grid.Index(r + dr, c + dc),
                    k % 2 == 0 ? core::CellLabel::kOccluded : core::CellLabel::kUnknown);
        }
      }
    }
    const FootholdSearch search = Search(map, Eigen::Vector3d::Zero(), limits);
    for (const Candidate& candidate : search.candidates) {
      if (candidate.verdict != Verdict::kAccepted) continue;
      for (int r = 0; r < kCells; ++r) {
        for (int c = 0; c < kCells; ++c) {
          const std::size_t i = map.grid.Index(r, c);
          if (map.LabelAt(i) == core::CellLabel::kKnown) continue;
          // No unseen cell reaches within the foot's rim plus the clearance.
          const Eigen::Vector2d gap =
              ((map.grid.CellCenter(r, c) - candidate.xy_m).cwiseAbs().array() - 0.5 * kRes)
                  .max(0.0)
                  .matrix();
          EXPECT_GT(gap.norm(), keep_out - 1e-9)
              << "seed " << seed << " candidate " << candidate.row << "," << candidate.col;
        }
      }
    }
    if (const Candidate* chosen = search.chosen()) {
      EXPECT_EQ(chosen->verdict, Verdict::kAccepted);
    }
    EXPECT_GT(search.verdict_counts[static_cast<int>(Verdict::kNotKnownUnderFoot)], 0);
    EXPECT_GT(search.verdict_counts[static_cast<int>(Verdict::kNearUnknown)], 0);
  }
}

TEST(FootholdPlanner, AllUnseenGroundGivesNoFoothold) {
  auto map = SampledMap(kOrigin, kRes, kCells, kCells, [](double, double) { return 0.0; });
  for (std::size_t i = 0; i < map.grid.size(); ++i) {
    SetUnseen(map, i, i % 2 ? core::CellLabel::kOccluded : core::CellLabel::kUnknown);
  }
  const FootholdSearch search = Search(map, Eigen::Vector3d::Zero());
  EXPECT_EQ(search.chosen(), nullptr);
  EXPECT_EQ(Accepted(search), 0);
}

TEST(FootholdPlanner, CellsOffTheMapCountAsUnknown) {
  // A map that ends at the reach's edge: candidates within the foot's
  // radius plus the clearance of that edge are refused.
  const auto map = SampledMap(kReachMin, kRes, 20, 20, [](double, double) { return 0.0; });
  const FootholdLimits limits;
  const FootholdSearch search = Search(map, Eigen::Vector3d::Zero(), limits);
  const double keep_out = 0.5 * limits.foot_diameter_m + limits.clearance_m;
  for (const Candidate& c : search.candidates) {
    const double to_edge = (kReachMax - c.xy_m.cwiseAbs()).minCoeff();
    EXPECT_EQ(c.verdict == Verdict::kAccepted, to_edge > keep_out) << c.xy_m.transpose();
  }
  // Centres at least 5 cells in from each edge: 10 x 10.
  EXPECT_EQ(Accepted(search), 100);
}

TEST(FootholdPlanner, MeasuresTheSlopeOfTiltedPlanesAndRefusesThoseBeyondTheLimit) {
  FootholdLimits limits;
  limits.max_slope_rad = 20.0 * kDeg;
  for (const double slope_deg : {0.0, 5.0, 15.0, 19.5, 20.5, 25.0, 40.0}) {
    const double g = std::tan(slope_deg * kDeg);
    // Downhill towards azimuth 30 degrees.
    const auto map = SampledMap(kOrigin, kRes, kCells, kCells, [g](double x, double y) {
      return -g * (std::cos(30 * kDeg) * x + std::sin(30 * kDeg) * y);
    });
    const FootholdSearch search = Search(map, Eigen::Vector3d::Zero(), limits);
    for (const Candidate& c : search.candidates) {
      EXPECT_NEAR(c.disc.slope_rad / kDeg, slope_deg, 0.01) << slope_deg;
      EXPECT_NEAR(c.disc.roughness_m, 0.0, 1e-4) << slope_deg;  // float layers
      EXPECT_EQ(c.verdict, slope_deg < 20.0 ? Verdict::kAccepted : Verdict::kTooSteep) << slope_deg;
    }
  }
}

TEST(FootholdPlanner, MeasuresRoughnessAndRefusesGroundRougherThanTheLimit) {
  FootholdLimits limits;
  limits.max_roughness_m = 0.03;
  for (const double amplitude : {0.01, 0.02, 0.04, 0.08}) {
    // A checkerboard of +-amplitude bumps, one cell each: RMS off any plane
    // is the amplitude (to within the few cells a fit can absorb).
    const auto map = SampledMap(kOrigin, kRes, kCells, kCells, [amplitude](double x, double y) {
      const int parity =
          (static_cast<int>(std::floor(x / kRes)) + static_cast<int>(std::floor(y / kRes))) & 1;
      return parity ? amplitude : -amplitude;
    });
    const FootholdSearch search = Search(map, Eigen::Vector3d::Zero(), limits);
    for (const Candidate& c : search.candidates) {
      EXPECT_NEAR(c.disc.roughness_m, amplitude, 0.05 * amplitude) << amplitude;
      EXPECT_EQ(c.verdict, amplitude <= 0.03 ? Verdict::kAccepted : Verdict::kTooRough)
          << amplitude;
    }
  }
}

TEST(FootholdPlanner, RefusesAFootWithOneRockUnderItsRim) {
  // One cell 12 cm proud: too little for the RMS limit over the foot's 45
  // cells, but its residual is beyond max_residual_m.
  const FootholdLimits limits;
  auto map = SampledMap(kOrigin, kRes, kCells, kCells, [](double, double) { return 0.0; });
  const int rock_row = 20, rock_col = 23;
  map.elevation_m[map.grid.Index(rock_row, rock_col)] = 0.12f;
  const FootholdSearch search = Search(map, Eigen::Vector3d::Zero(), limits);
  int refused = 0;
  for (const Candidate& c : search.candidates) {
    const int dr = std::abs(c.row - rock_row), dc = std::abs(c.col - rock_col);
    const bool rock_under_foot = dr <= 3 && dc <= 3 && !(dr == 3 && dc == 3);
    if (!rock_under_foot) {
      EXPECT_EQ(c.verdict, Verdict::kAccepted);
      continue;
    }
    EXPECT_EQ(c.verdict, Verdict::kTooRough) << c.row << "," << c.col;
    EXPECT_LT(c.disc.roughness_m, limits.max_roughness_m);
    ++refused;
  }
  EXPECT_EQ(refused, 45);
}

// Two terraces: z = 0 for x < 0.1, z = high for x >= 0.1 (an edge no foot
// may straddle: its plane is steep or rough).
core::ElevationMap Terraces(double high_m) {
  return SampledMap(kOrigin, kRes, kCells, kCells,
                    [high_m](double x, double) { return x < 0.1 ? 0.0 : high_m; });
}

TEST(FootholdPlanner, PrefersTheLeastHeightChangeFromTheCurrentFoot) {
  const core::ElevationMap map = Terraces(0.3);
  // The current foot on the high terrace: the foot stays high even though
  // the low terrace holds the nominal place (the origin).
  const FootholdSearch high = Search(map, Eigen::Vector3d(0.3, 0.0, 0.3));
  ASSERT_NE(high.chosen(), nullptr);
  EXPECT_NEAR(high.chosen()->disc.height_m, 0.3, 1e-6);
  EXPECT_NEAR(high.chosen()->height_change_m, 0.0, 1e-6);
  // The current foot low: the low terrace, as near the nominal place as a
  // foot clear of the edge goes (its cells end short of x = 0.1).
  const FootholdSearch low = Search(map, Eigen::Vector3d(-0.3, 0.0, 0.02));
  ASSERT_NE(low.chosen(), nullptr);
  EXPECT_NEAR(low.chosen()->disc.height_m, 0.0, 1e-6);
  EXPECT_NEAR(low.chosen()->xy_m.x(), -0.075, 1e-9);
  EXPECT_NEAR(std::abs(low.chosen()->xy_m.y()), 0.025, 1e-9);
  // Every accepted candidate costs at least the chosen one.
  for (const Candidate& c : low.candidates) {
    if (c.verdict == Verdict::kAccepted) {
      EXPECT_GE(c.cost, low.chosen()->cost);
    }
  }
}

TEST(FootholdPlanner, NeverStraddlesAnEdge) {
  const core::ElevationMap map = Terraces(0.3);
  const FootholdLimits limits;
  const FootholdSearch search = Search(map, Eigen::Vector3d(0.0, 0.0, 0.15), limits);
  for (const Candidate& c : search.candidates) {
    // The foot's cells reach 0.15 m from its centre; the edge lies at 0.1.
    const bool straddles = std::abs(c.xy_m.x() - 0.1) < 0.5 * limits.foot_diameter_m;
    EXPECT_EQ(c.verdict == Verdict::kAccepted, !straddles) << c.xy_m.transpose();
  }
}

TEST(FootholdPlanner, KeepsClearOfTheFeetAlreadyPlaced) {
  const auto map = SampledMap(kOrigin, kRes, kCells, kCells, [](double, double) { return 0.0; });
  const FootholdLimits limits;
  const Eigen::Vector2d other(0.1, 0.0);
  const FootholdSearch search = SearchFoothold(map, kReachMin, kReachMax, Eigen::Vector3d::Zero(),
                                               Eigen::Vector2d::Zero(), limits, {other});
  for (const Candidate& c : search.candidates) {
    const bool near = (c.xy_m - other).norm() < limits.min_foot_spacing_m;
    EXPECT_EQ(c.verdict, near ? Verdict::kNearOtherFoot : Verdict::kAccepted);
  }
  ASSERT_NE(search.chosen(), nullptr);
  EXPECT_GE((search.chosen()->xy_m - other).norm(), limits.min_foot_spacing_m);
  EXPECT_GT(search.verdict_counts[static_cast<int>(Verdict::kNearOtherFoot)], 0);
}

TEST(FootholdPlanner, LimitsNameTheFieldTheyRefuse) {
  FootholdLimits limits;
  EXPECT_TRUE(limits.Validate().ok());
  limits.max_slope_rad = 95.0 * kDeg;
  EXPECT_NE(limits.Validate("--").message().find("--max_slope_deg"), std::string::npos);
  limits = FootholdLimits();
  limits.foot_diameter_m = 0.0;
  EXPECT_NE(limits.Validate("--").message().find("--foot_diameter_m"), std::string::npos);
  limits = FootholdLimits();
  limits.clearance_m = -0.1;
  EXPECT_NE(limits.Validate().message().find("clearance_m"), std::string::npos);
}

}  // namespace
}  // namespace locus::planner
