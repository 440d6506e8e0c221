// The foothold planner walks the simulated robot over the obstacle course:
// the real locus-server (a child process, memory store) gets the
// simulator's frames as the robot walks, the planner (client library) picks
// each leg's foothold from the server's BODY_AT maps, the simulated feet
// stand there, and every foothold is checked against the ground truth.

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/frame_uploader.h"
#include "client/planner/step_plan_output.h"
#include "client/planner/step_planner.h"
#include "client/terrain_map_client.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "sensor_bridge/sim/obstacle_course.h"
#include "sensor_bridge/sim/scanner_simulator.h"
#include "sensor_bridge/sim/walk.h"
#include "tests/client/planner/foothold_truth.h"
#include "tests/integration/child_process.h"
#include "tests/support/status_matchers.h"

namespace locus::planner {
namespace {

using ::locus::testing::ChildProcess;
using ::locus::testing::IsOk;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr uint64_t kCourseSeed = 1;
constexpr double kNoiseSigmaM = 0.02;
constexpr int kApproachFrames = 6;  // nominal feet, before the planner takes over
constexpr double kApproachStartXM = -3.0;
constexpr int kPlannedSteps = 50;
constexpr double kStrideM = 0.5;
constexpr char kSourceId[] = "planner-walk";
// Acceptance: true slope under a chosen foot, true height within this many
// of the map's standard deviations of its mapped height.
constexpr double kMaxTrueSlopeRad = 30.0 * kDeg;
constexpr double kMaxSigmas = 3.0;

// The robot: level, heading +x along y = path_y_m, its body origin
// body_height_m above the true ground under it (the simulator's walk,
// walk.h).
core::Pose3 BodyPoseAt(const sim::HeightField& terrain, double x_m, double path_y_m) {
  const double z = terrain.HeightAt(x_m, path_y_m) + sim::WalkOptions{}.body_height_m;
  return core::PoseFromTranslationRpy(Eigen::Vector3d(x_m, path_y_m, z), 0.0, 0.0, 0.0);
}

// Feet at their nominal places under `body`, on the true ground.
std::vector<Eigen::Vector3d> NominalFeet(const sim::HeightField& terrain, const core::Pose3& body,
                                         const std::vector<LegReach>& legs) {
  std::vector<Eigen::Vector3d> feet;
  for (const LegReach& leg : legs) {
    Eigen::Vector3d p = body * Eigen::Vector3d(leg.nominal_xy_m.x(), leg.nominal_xy_m.y(), 0.0);
    p.z() = terrain.HeightAt(p.x(), p.y());
    feet.push_back(p);
  }
  return feet;
}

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

// The walk's path: the robot heads +x along y = path_y_m.
class PlannerWalk : public ::testing::TestWithParam<double> {
 protected:
  double path_y_m() const { return path_y_m_; }

  void SetUp() override {
    dir_ = locus::testing::MakeTempDir();
    const std::string port_file = dir_ + "/port";
    auto server = ChildProcess::Start(
        LOCUS_SERVER_PATH, {"--listen", "127.0.0.1:0", "--store", "memory", "--port_file", port_file},
        dir_ + "/server.log");
    ASSERT_THAT(server, IsOk());
    server_.emplace(*std::move(server));
    auto port = locus::testing::WaitForPortFile(port_file, absl::Seconds(30));
    ASSERT_THAT(port, IsOk());
    address_ = absl::StrCat("127.0.0.1:", *port);
    auto client = client::TerrainMapClient::Connect(address_);
    ASSERT_THAT(client, IsOk());
    client_ = *std::move(client);
    ASSERT_THAT(client_->WaitForReady(absl::Seconds(30)), IsOk());
    auto uploader = client::FrameUploader::Open(*client_);
    ASSERT_THAT(uploader, IsOk());
    uploader_ = *std::move(uploader);
  }

  void TearDown() override {
    uploader_.reset();
    client_.reset();
    if (server_) server_->Signal(SIGTERM);
    if (HasFailure()) std::printf("server log:\n%s\n", locus::testing::ReadFile(dir_ + "/server.log").c_str());
  }

  // Acquires and stores the frame of the robot standing at `body` on `feet`.
  void AcquireFrame(const sim::ScannerSimulator& scanner, const core::Pose3& body,
                    const std::vector<Eigen::Vector3d>& feet) {
    core::RobotState robot;
    robot.body_in_world = body;
    for (int i = 0; i < core::kLegCount; ++i) {
      robot.legs[i].foot_in_body_m = body.inverse() * feet[i];
      robot.legs[i].in_contact = true;
    }
    ++frames_;
    const core::RangeFrame frame =
        scanner.Acquire(robot, sim::DefaultSensorInBody(), kSourceId, frames_,
                        sim::kDefaultWalkEpochNs + static_cast<int64_t>(frames_) * 2'000'000'000);
    auto ack = uploader_->SendAndWait(frame);
    ASSERT_THAT(ack, IsOk());
  }

  // The approach: the robot walks up to the start on its nominal feet, so
  // that the ground under its rear legs has been seen. Returns the body's x
  // at the last frame, `feet` the feet there.
  double Approach(const sim::HeightField& terrain, const sim::ScannerSimulator& scanner,
                  const std::vector<LegReach>& legs, std::vector<Eigen::Vector3d>& feet) {
    double x_m = kApproachStartXM;
    for (int i = 0; i < kApproachFrames; ++i, x_m += kStrideM) {
      feet = NominalFeet(terrain, BodyPoseAt(terrain, x_m, path_y_m_), legs);
      AcquireFrame(scanner, BodyPoseAt(terrain, x_m, path_y_m_), feet);
      if (HasFatalFailure()) break;
    }
    return x_m - kStrideM;
  }

  double path_y_m_ = 0.0;
  std::string address_;
  std::string dir_;
  std::optional<ChildProcess> server_;
  std::unique_ptr<client::TerrainMapClient> client_;
  std::unique_ptr<client::FrameUploader> uploader_;
  uint64_t frames_ = 0;
};

// Checks one chosen foothold against the truth; adds to the figures.
void CheckFoothold(const sim::ObstacleCourseLayout& layout, const sim::HeightField& terrain,
                   const LegPlan& plan, const FootholdLimits& limits, int step,
                   WalkFigures& figures) {
  const Candidate& chosen = *plan.search.chosen();
  const testing::FootTruth truth = testing::MeasureFootTruth(
      layout, terrain, plan.foot_in_world_m.head<2>(), 0.5 * limits.foot_diameter_m);
  const std::size_t cell = plan.map.grid.Index(chosen.row, chosen.col);
  const Eigen::Vector3d mapped_world =
      plan.map.map_in_world * Eigen::Vector3d(chosen.xy_m.x(), chosen.xy_m.y(), plan.map.elevation_m[cell]);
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
  path_y_m_ = GetParam();
  const absl::Time start = absl::Now();
  const sim::ObstacleCourseLayout layout = sim::MakeObstacleCourseLayout(kCourseSeed);
  const sim::HeightField terrain = sim::RenderObstacleCourse(layout);
  sim::ScannerSimOptions scanner_options;
  scanner_options.range_noise_sigma_m = kNoiseSigmaM;
  const sim::ScannerSimulator scanner(terrain, scanner_options, kCourseSeed);
  StepRequest request;
  request.source_id = kSourceId;
  // The planner's default legs are the simulator's hexapod.
  ASSERT_EQ(request.legs.size(), static_cast<std::size_t>(core::kLegCount));
  for (int i = 0; i < core::kLegCount; ++i) {
    EXPECT_EQ(request.legs[i].nominal_xy_m,
              Eigen::Vector2d(sim::kHexapodFeetXyBodyM[i][0], sim::kHexapodFeetXyBodyM[i][1]));
  }

  std::vector<Eigen::Vector3d> feet;
  double x_m = Approach(terrain, scanner, request.legs, feet);
  if (HasFatalFailure()) return;

  WalkFigures figures;
  for (int step = 1; step <= kPlannedSteps; ++step) {
    request.feet_in_world_m = feet;
    absl::StatusOr<std::vector<LegPlan>> plans;
    double stride = kStrideM;
    for (; stride >= kStrideM / 4; stride /= 2) {
      request.next_body_in_world = BodyPoseAt(terrain, x_m + stride, path_y_m_);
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
      AcquireFrame(scanner, BodyPoseAt(terrain, x_m, path_y_m_), feet);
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
      path_y_m_, kPlannedSteps, kApproachStartXM + (kApproachFrames - 1) * kStrideM, x_m, seconds,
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
                           return cm == 0 ? std::string("AlongY0")
                                          : absl::StrCat(cm > 0 ? "Left" : "Right",
                                                         std::abs(cm), "cm");
                         });


// locus-planner itself, against the same server after the approach.
class LocusPlannerProgram : public PlannerWalk {
 protected:
  void SetUp() override {
    PlannerWalk::SetUp();
    if (HasFatalFailure()) return;
    layout_ = sim::MakeObstacleCourseLayout(kCourseSeed);
    terrain_ = std::make_unique<sim::HeightField>(sim::RenderObstacleCourse(layout_));
    scanner_ = std::make_unique<sim::ScannerSimulator>(*terrain_, sim::ScannerSimOptions{}, 1);
    x_m_ = Approach(*terrain_, *scanner_, DefaultHexapodLegs(), feet_);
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

TEST_F(LocusPlannerProgram, BadUsageExitsTwoNamingTheFlag) {
  const std::string pose = PoseFlag(x_m_);
  EXPECT_EQ(Run({"--body_pose", pose}, "no_next"), 2);
  EXPECT_NE(output_.find("--next_body_pose"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", "1,2"}, "bad_pose"), 2);
  EXPECT_NE(output_.find("--next_body_pose"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", pose, "--feet", "0,0,0"}, "feet"), 2);
  EXPECT_NE(output_.find("--feet"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", pose, "--max_slope_deg", "95"}, "slope"),
            2);
  EXPECT_NE(output_.find("--max_slope_deg"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", pose, "--legs_file", "/nonexistent"},
                "legs"),
            2);
  EXPECT_NE(output_.find("--legs_file"), std::string::npos) << output_;
  EXPECT_EQ(Run({"--body_pose", pose, "--next_body_pose", pose, "--no_such_flag", "1"}, "flag"), 2);
  EXPECT_NE(output_.find("--no_such_flag"), std::string::npos) << output_;
}

}  // namespace
}  // namespace locus::planner
