// One leg planned on a map at hand (no server): the map request asks for
// the leg's reach at the next body pose, a chosen foothold lands in the
// world where the map says, and with no foothold the foot holds while it
// stays in reach; the JSON and the picture show the plan.

#include "client/planner/step_planner.h"

#include <cmath>

#include "client/planner/step_plan_output.h"
#include "gtest/gtest.h"
#include "tests/client/planner/generated_map.h"

namespace locus::planner {
namespace {

using testing::SampledMap;
using testing::SetUnseen;

const LegReach kLeg{"front_left", Eigen::Vector2d(1.2, 1.0), Eigen::Vector2d(0.5, 0.3)};

StepRequest NextPoseRequest() {
  StepRequest request;
  request.next_body_in_world =
      core::PoseFromTranslationRpy(Eigen::Vector3d(10.0, 5.0, 2.0), 0.0, 0.0, M_PI / 2);
  request.legs = {kLeg};
  return request;
}

// The leg's map in the next body frame: ground 2 m below the body, as the
// server would answer LegMapRequest.
core::ElevationMap LegGround(const StepRequest& request) {
  core::ElevationMap map =
      SampledMap(Eigen::Vector2d(0.3, 0.3), 0.05, 28, 36, [](double, double) { return -2.0; });
  map.map_in_world = request.next_body_in_world;
  return map;
}

TEST(StepPlanner, AsksForTheReachGrownByTheFootAndClearanceInTheNextBodyFrame) {
  const StepRequest request = NextPoseRequest();
  const v1::MapRequest map_request = LegMapRequest(kLeg, request);
  EXPECT_EQ(map_request.reference_frame(), v1::REFERENCE_FRAME_BODY_AT);
  EXPECT_DOUBLE_EQ(map_request.pose_in_world().translation_m().x(), 10.0);
  ASSERT_EQ(map_request.polygon_size(), 4);
  // 0.7 .. 1.7 along x grown by 0.15 + 0.1 + 0.05.
  EXPECT_NEAR(map_request.polygon(0).x_m(), 0.4, 1e-12);
  EXPECT_NEAR(map_request.polygon(2).x_m(), 2.0, 1e-12);
  EXPECT_NEAR(map_request.polygon(0).y_m(), 0.4, 1e-12);
  EXPECT_NEAR(map_request.polygon(2).y_m(), 1.6, 1e-12);
  EXPECT_DOUBLE_EQ(map_request.resolution_m(), 0.05);
}

TEST(StepPlanner, AChosenFootholdLandsInTheWorldWhereTheMapSays) {
  const StepRequest request = NextPoseRequest();
  // The current foot in the world, 2 m below the next body pose's origin
  // plane: heading +y, so body (1.2, 1.0) is world (9.0, 6.2).
  const Eigen::Vector3d foot_world(9.0, 5.8, 0.0);
  const LegPlan plan = PlanLegOnMap(kLeg, LegGround(request), foot_world, request);
  ASSERT_EQ(plan.outcome, LegOutcome::kStep);
  EXPECT_NEAR(plan.foot_in_body_m.z(), -2.0, 1e-6);
  EXPECT_NEAR((plan.foot_in_body_m.head<2>() - kLeg.nominal_xy_m).norm(), 0.0, 0.04);
  EXPECT_NEAR(plan.foot_in_world_m.x(), 9.0, 0.04);
  EXPECT_NEAR(plan.foot_in_world_m.y(), 6.2, 0.04);
  EXPECT_NEAR(plan.foot_in_world_m.z(), 0.0, 1e-6);
  EXPECT_NEAR(plan.current_foot_m.x(), 0.8, 1e-9);  // 0.4 m behind, in the next body frame
}

TEST(StepPlanner, WithNoFootholdTheFootHoldsWhileInReachElseNone) {
  const StepRequest request = NextPoseRequest();
  core::ElevationMap map = LegGround(request);
  for (std::size_t i = 0; i < map.grid.size(); ++i) {
    SetUnseen(map, i, core::CellLabel::kUnknown);
  }
  const Eigen::Vector3d in_reach = request.next_body_in_world * Eigen::Vector3d(0.8, 1.1, -2.0);
  const LegPlan held = PlanLegOnMap(kLeg, map, in_reach, request);
  EXPECT_EQ(held.outcome, LegOutcome::kHold);
  EXPECT_TRUE(held.foot_in_world_m.isApprox(in_reach));
  const Eigen::Vector3d behind = request.next_body_in_world * Eigen::Vector3d(0.6, 1.1, -2.0);
  EXPECT_EQ(PlanLegOnMap(kLeg, map, behind, request).outcome, LegOutcome::kNone);
}

TEST(StepPlanOutput, JsonAndPictureShowEachLegsChoice) {
  const StepRequest request = NextPoseRequest();
  const Eigen::Vector3d foot_world(9.0, 5.8, 0.0);
  const std::vector<LegPlan> plans = {PlanLegOnMap(kLeg, LegGround(request), foot_world, request)};
  const std::string json = StepPlanJson(plans);
  EXPECT_NE(json.find("\"leg\": \"front_left\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"outcome\": \"step\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"accepted\": "), std::string::npos) << json;

  auto rendered = RenderStepPlan(plans, request.limits.foot_diameter_m);
  ASSERT_TRUE(rendered.ok()) << rendered.status();
  const core::GridGeometry& grid = plans[0].map.grid;
  const Candidate& chosen = *plans[0].search.chosen();
  // The chosen foot's circle: white on its rim, a foot radius from the centre.
  const cv::Point centre = rendered->MapPointPixel(grid, chosen.xy_m);
  const int radius_px = static_cast<int>(std::lround(0.15 / 0.05 * rendered->cell_px));
  EXPECT_EQ(rendered->image.at<cv::Vec3b>(centre.y, centre.x + radius_px), kChosenBgr);
  // An accepted candidate's dot, green, away from the circle.
  int green = 0;
  for (const Candidate& c : plans[0].search.candidates) {
    if (c.verdict != Verdict::kAccepted || (c.xy_m - chosen.xy_m).norm() < 0.3) continue;
    const cv::Point p = rendered->MapPointPixel(grid, c.xy_m);
    green += rendered->image.at<cv::Vec3b>(p.y, p.x) == kAcceptedBgr;
  }
  EXPECT_GT(green, 50);
}

}  // namespace
}  // namespace locus::planner
