// The foothold planner walks the simulated robot over the obstacle course:
// the real locus-server (a child process, memory store) gets the
// simulator's frames as the robot walks, the planner (client library) picks
// each leg's foothold from the server's BODY_AT maps, the simulated feet
// stand there, and every foothold is checked against the ground truth.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/planner/step_planner.h"
#include "gtest/gtest.h"
#include "sensor_bridge/sim/obstacle_course.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "tests/client/planner/foothold_truth.h"
#include "tests/integration/planner_server_test.h"
#include "tests/support/status_matchers.h"

namespace locus::planner {
namespace {

using ::locus::testing::IsOk;
using testing::BodyPoseAt;
using testing::kApproachFrames;
using testing::kApproachStartXM;
using testing::kCourseSeed;
using testing::kDeg;
using testing::kSourceId;
using testing::kStrideM;

constexpr double kNoiseSigmaM = 0.02;
constexpr int kPlannedSteps = 50;
// Acceptance: true slope under a chosen foot, true height within this many
// of the map's standard deviations of its mapped height.
constexpr double kMaxTrueSlopeRad = 30.0 * kDeg;
constexpr double kMaxSigmas = 3.0;

struct WalkFigures {
  int footholds = 0;
  int holds = 0;
  int shortened_steps = 0;  // a leg found none at the full stride
  int standing_steps = 0;   // none even at the shortest stride: the body stayed
  double worst_true_slope_deg = 0.0;
  double worst_sigmas = 0.0;
  double worst_height_range_m = 0.0;
  int ditch_wall_footholds = 0;
  int boulder_edge_footholds = 0;
  // Footholds chosen with some candidate of the leg's reach refused: ground
  // the planner had to avoid was within reach.
  int footholds_beside_refused = 0;
  std::array<int64_t, kVerdictCount> verdicts{};
  std::vector<std::string> events;
};

// The walk's path: the robot heads +x along y = GetParam().
class PlannerWalk : public testing::PlannerServerTest,
                    public ::testing::WithParamInterface<double> {};

// Checks one chosen foothold against the truth; adds to the figures.
void CheckFoothold(const sim::ObstacleCourseLayout& layout, const sim::HeightField& terrain,
                   const LegPlan& plan, const FootholdLimits& limits, int step,
                   WalkFigures& figures) {
  const Candidate& chosen = *plan.search.chosen();
  const testing::FootTruth truth = testing::MeasureFootTruth(
      layout, terrain, plan.foot_in_world_m.head<2>(), 0.5 * limits.foot_diameter_m);
  const std::size_t cell = plan.map.grid.Index(chosen.row, chosen.col);
  const Eigen::Vector3d mapped_world =
      plan.map.map_in_world *
      Eigen::Vector3d(chosen.xy_m.x(), chosen.xy_m.y(), plan.map.elevation_m[cell]);
  const double sigmas = std::abs(truth.height_m - mapped_world.z()) / plan.map.stddev_m[cell];
  ++figures.footholds;
  const int accepted = plan.search.verdict_counts[static_cast<int>(Verdict::kAccepted)];
  figures.footholds_beside_refused += accepted < static_cast<int>(plan.search.candidates.size());
  for (int v = 0; v < kVerdictCount; ++v) figures.verdicts[v] += plan.search.verdict_counts[v];
  figures.worst_true_slope_deg = std::max(figures.worst_true_slope_deg, truth.slope_rad / kDeg);
  figures.worst_sigmas = std::max(figures.worst_sigmas, sigmas);
  figures.worst_height_range_m = std::max(figures.worst_height_range_m, truth.height_range_m);
  figures.ditch_wall_footholds += truth.on_ditch_wall;
  figures.boulder_edge_footholds += truth.on_boulder_edge;
  const std::string where = absl::StrFormat("step %d %s at (%.2f, %.2f)", step, plan.leg.name,
                                            plan.foot_in_world_m.x(), plan.foot_in_world_m.y());
  EXPECT_LE(truth.slope_rad, kMaxTrueSlopeRad) << where;
  EXPECT_LE(sigmas, kMaxSigmas) << where << ": true " << truth.height_m << " mapped "
                                << mapped_world.z() << " stddev " << plan.map.stddev_m[cell];
  EXPECT_FALSE(truth.on_ditch_wall) << where;
  EXPECT_FALSE(truth.on_boulder_edge) << where;
}

bool AnyLegWithout(const std::vector<LegPlan>& plans) {
  return std::any_of(plans.begin(), plans.end(),
                     [](const LegPlan& p) { return p.outcome == LegOutcome::kNone; });
}

TEST_P(PlannerWalk, FiftyStepsOverTheObstacleCourseStandOnlyOnGroundTheTruthAgreesWith) {
  const double path_y_m = GetParam();
  const absl::Time start = absl::Now();
  const sim::ObstacleCourseLayout layout = sim::MakeObstacleCourseLayout(kCourseSeed);
  const sim::HeightField terrain = sim::RenderObstacleCourse(layout);
  sim::ScannerSimOptions scanner_options;
  scanner_options.range_noise_sigma_m = kNoiseSigmaM;
  const sim::ScannerSimulator scanner(terrain, scanner_options, kCourseSeed);
  StepRequest request;
  request.source_id = kSourceId;
  // The planner's default legs are the simulator's hexapod.
  ASSERT_EQ(request.legs.size(), static_cast<std::size_t>(sim::kHexapodLegCount));
  for (int i = 0; i < sim::kHexapodLegCount; ++i) {
    EXPECT_EQ(request.legs[i].nominal_xy_m,
              Eigen::Vector2d(sim::kHexapodFeetXyBodyM[i][0], sim::kHexapodFeetXyBodyM[i][1]));
  }

  std::vector<Eigen::Vector3d> feet;
  double x_m = Approach(terrain, scanner, request.legs, path_y_m, feet);
  if (HasFatalFailure()) return;

  WalkFigures figures;
  for (int step = 1; step <= kPlannedSteps; ++step) {
    request.feet_in_world_m = feet;
    absl::StatusOr<std::vector<LegPlan>> plans;
    double stride = kStrideM;
    for (; stride >= kStrideM / 4; stride /= 2) {
      request.next_body_in_world = BodyPoseAt(terrain, x_m + stride, path_y_m);
      plans = PlanStep(*client_, request);
      ASSERT_THAT(plans, IsOk());
      if (!AnyLegWithout(*plans)) break;
      for (const LegPlan& p : *plans) {
        if (p.outcome == LegOutcome::kNone) {
          figures.events.push_back(absl::StrFormat("step %d: %s found no foothold at stride %.3f m",
                                                   step, p.leg.name, stride));
        }
      }
    }
    if (stride < kStrideM) ++figures.shortened_steps;
    if (AnyLegWithout(*plans)) {
      // Even the shortest stride leaves a leg without ground: the robot
      // stands where it is (every foot still stands in its reach).
      ++figures.standing_steps;
      figures.events.push_back(absl::StrFormat("step %d: the robot stood still", step));
      AcquireFrame(scanner, BodyPoseAt(terrain, x_m, path_y_m), feet);
      continue;
    }
    x_m += stride;
    for (std::size_t i = 0; i < plans->size(); ++i) {
      const LegPlan& plan = (*plans)[i];
      if (plan.outcome == LegOutcome::kHold) {
        ++figures.holds;
        continue;
      }
      CheckFoothold(layout, terrain, plan, request.limits, step, figures);
      // The simulated foot stands on the true ground at the chosen place.
      feet[i] = plan.foot_in_world_m;
      feet[i].z() = terrain.HeightAt(feet[i].x(), feet[i].y());
    }
    AcquireFrame(scanner, request.next_body_in_world, feet);
    if (HasFatalFailure()) return;
  }

  const double seconds = absl::ToDoubleSeconds(absl::Now() - start);
  std::string verdicts;
  for (int v = 0; v < kVerdictCount; ++v) {
    absl::StrAppend(&verdicts, v ? ", " : "", VerdictName(static_cast<Verdict>(v)), " ",
                    figures.verdicts[v]);
  }
  std::printf(
      "planner walk along y = %.1f m: %d planned steps, body from x = %.2f to %.2f m, %.1f s\n"
      "  footholds chosen %d, holds %d, steps shortened %d, steps standing %d\n"
      "  worst true slope under a foot %.2f deg, worst |true - mapped| / stddev %.2f, worst true "
      "height range under a foot %.3f m\n"
      "  footholds on the ditch's walls %d, on a boulder's edge %d; chosen beside refused "
      "candidates %d\n  candidates of the chosen footholds' legs: %s\n",
      path_y_m, kPlannedSteps, kApproachStartXM + (kApproachFrames - 1) * kStrideM, x_m, seconds,
      figures.footholds, figures.holds, figures.shortened_steps, figures.standing_steps,
      figures.worst_true_slope_deg, figures.worst_sigmas, figures.worst_height_range_m,
      figures.ditch_wall_footholds, figures.boulder_edge_footholds,
      figures.footholds_beside_refused, verdicts.c_str());
  for (const std::string& event : figures.events) std::printf("  %s\n", event.c_str());
  // The walk crosses the ditch (x = 17) and passes the boulders beside it.
  EXPECT_GT(x_m, layout.ditch.center_x_m + 1.0);
  EXPECT_GT(figures.footholds, 4 * kPlannedSteps);
}

// Along the default walk's line, and 0.6 m to either side: the left feet
// then reach the boulders at x = 5 and 12, the right feet the ramp's edge
// and the boulder at x = 7.5.
INSTANTIATE_TEST_SUITE_P(Paths, PlannerWalk, ::testing::Values(0.0, 0.6, -0.6),
                         [](const ::testing::TestParamInfo<double>& info) {
                           const int cm = static_cast<int>(std::lround(info.param * 100));
                           return cm == 0
                                      ? std::string("AlongY0")
                                      : absl::StrCat(cm > 0 ? "Left" : "Right", std::abs(cm), "cm");
                         });

}  // namespace
}  // namespace locus::planner
