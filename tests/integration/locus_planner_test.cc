// locus-planner itself against the real locus-server, after the simulated
// robot's approach: JSON, text and PNG output, the pose flags, and usage
// errors naming the flag.

#include <algorithm>
#include <cmath>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "client/planner/step_plan_output.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "sensor_bridge/sim/obstacle_course.h"
#include "tests/integration/planner_server_test.h"
#include "tests/support/status_matchers.h"

namespace locus::planner {
namespace {

using ::locus::testing::IsOk;
using testing::BodyPoseAt;
using testing::kCourseSeed;
using testing::kDeg;
using testing::kStrideM;

// locus-planner itself, against the same server after the approach.
class LocusPlannerProgram : public testing::PlannerServerTest {
 protected:
  void SetUp() override {
    PlannerServerTest::SetUp();
    if (HasFatalFailure()) return;
    layout_ = sim::MakeObstacleCourseLayout(kCourseSeed);
    terrain_ = std::make_unique<sim::HeightField>(sim::RenderObstacleCourse(layout_));
    scanner_ = std::make_unique<sim::ScannerSimulator>(*terrain_, sim::ScannerSimOptions{}, 1);
    x_m_ = Approach(*terrain_, *scanner_, DefaultHexapodLegs(), 0.0, feet_);
  }

  // "x,y,z,yaw_deg" of the level body at x.
  std::string PoseFlag(double x_m) const {
    const Eigen::Vector3d t = BodyPoseAt(*terrain_, x_m, 0.0).translation();
    return absl::StrFormat("%.6f,%.6f,%.6f,0", t.x(), t.y(), t.z());
  }

  // Runs locus-planner with `args` after --server: its exit code; stdout and
  // stderr in output_.
  int Run(std::vector<std::string> args, const std::string& name) {
    args.insert(args.begin(), {"--server", address_});
    const std::string log = absl::StrCat(dir_, "/", name, ".log");
    auto code = locus::testing::RunProgram(LOCUS_PLANNER_PATH, args, log, absl::Seconds(120));
    EXPECT_THAT(code, IsOk());
    output_ = locus::testing::ReadFile(log);
    return code.ok() ? *code : -1;
  }

  sim::ObstacleCourseLayout layout_;
  std::unique_ptr<sim::HeightField> terrain_;
  std::unique_ptr<sim::ScannerSimulator> scanner_;
  double x_m_ = 0.0;
  std::vector<Eigen::Vector3d> feet_;
  std::string output_;
};

TEST_F(LocusPlannerProgram, PrintsEachLegsFootholdAsJsonAndDrawsTheCandidates) {
  const std::string png = dir_ + "/plan.png";
  ASSERT_EQ(Run({"--body_pose", PoseFlag(x_m_), "--next_body_pose", PoseFlag(x_m_ + kStrideM),
                 "--json", "--png", png},
                "json"),
            0)
      << output_;
  for (const LegReach& leg : DefaultHexapodLegs()) {
    EXPECT_NE(output_.find(absl::StrCat("\"leg\": \"", leg.name, "\", \"outcome\": \"step\"")),
              std::string::npos)
        << output_;
  }
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  int accepted = 0, chosen = 0;
  for (auto it = image.begin<cv::Vec3b>(); it != image.end<cv::Vec3b>(); ++it) {
    accepted += *it == kAcceptedBgr;
    chosen += *it == kChosenBgr;
  }
  EXPECT_GT(accepted, 1000);  // dots of hundreds of accepted candidates
  EXPECT_GT(chosen, 6 * 50);  // six foot circles (and the white outlines)
}

TEST_F(LocusPlannerProgram, TakesTheFeetGivenInTheBodyFrameAndPrintsText) {
  std::vector<std::string> feet;
  const core::Pose3 body = BodyPoseAt(*terrain_, x_m_, 0.0);
  for (const Eigen::Vector3d& foot : feet_) {
    const Eigen::Vector3d f = body.inverse() * foot;
    feet.push_back(absl::StrFormat("%.4f,%.4f,%.4f", f.x(), f.y(), f.z()));
  }
  ASSERT_EQ(Run({"--body_pose", PoseFlag(x_m_), "--next_body_pose", PoseFlag(x_m_ + kStrideM),
                 "--feet", absl::StrJoin(feet, ";")},
                "text"),
            0)
      << output_;
  EXPECT_NE(output_.find("rear_right step world ("), std::string::npos) << output_;
  EXPECT_NE(output_.find("candidates accepted"), std::string::npos) << output_;
}

TEST_F(LocusPlannerProgram, StepsFromTheNewestStoredBodyPoseByAnAdvanceAndATurn) {
  ASSERT_EQ(Run({"--advance_m", "0.75", "--turn_deg", "10", "--json"}, "advance"), 0) << output_;
  const std::vector<LegReach> legs = DefaultHexapodLegs();
  for (const LegReach& leg : legs) {
    EXPECT_NE(output_.find(absl::StrCat("\"leg\": \"", leg.name, "\", \"outcome\": \"step\"")),
              std::string::npos)
        << output_;
  }
  // The front left foot, at its nominal place under the newest body pose,
  // seen from that pose moved 0.75 m forward and turned 10 degrees left.
  const core::Pose3 body = BodyPoseAt(*terrain_, x_m_, 0.0);
  const core::Pose3 next =
      body * core::PoseFromTranslationRpy(Eigen::Vector3d(0.75, 0.0, 0.0), 0.0, 0.0, 10.0 * kDeg);
  const Eigen::Vector3d expected = next.inverse() * feet_[0];
  std::smatch match;
  ASSERT_TRUE(std::regex_search(
      output_, match,
      std::regex("\"current_foot_body_m\": \\[([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)\\]")))
      << output_;
  EXPECT_NEAR(std::stod(match[1]), expected.x(), 0.01) << output_;
  EXPECT_NEAR(std::stod(match[2]), expected.y(), 0.01) << output_;
}

TEST_F(LocusPlannerProgram, BadUsageExitsTwoNamingTheFlag) {
  const std::string pose = PoseFlag(x_m_);
  EXPECT_EQ(Run({"--body_pose", pose}, "no_next"), 2);
  EXPECT_NE(output_.find("--next_body_pose"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--next_body_pose", pose, "--advance_m", "0.5"}, "both"), 2);
  EXPECT_NE(output_.find("--next_body_pose"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", "1,2,3", "--advance_m", "0.5"}, "bad_body"), 2);
  EXPECT_NE(output_.find("--body_pose"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", "1,2"}, "bad_pose"), 2);
  EXPECT_NE(output_.find("--next_body_pose"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", pose, "--feet", "0,0,0"}, "feet"), 2);
  EXPECT_NE(output_.find("--feet"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", pose, "--max_slope_deg", "95"}, "slope"),
            2);
  EXPECT_NE(output_.find("--max_slope_deg"), std::string::npos) << output_;
  EXPECT_EQ(
      Run({"--body_pose", pose, "--next_body_pose", pose, "--legs_file", "/nonexistent"}, "legs"),
      2);
  EXPECT_NE(output_.find("--legs_file"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", pose, "--no_such_flag", "1"}, "flag"), 2);
  EXPECT_NE(output_.find("--no_such_flag"), std::string::npos) << output_;
}

}  // namespace
}  // namespace locus::planner