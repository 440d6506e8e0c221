// locus-planner: footholds for the next step of a walking robot.
//
//   locus-planner --server ADDR [--body_pose x,y,z,yaw_deg]
//       (--next_body_pose x,y,z,yaw_deg | --advance_m D [--turn_deg T])
//       [--feet "x,y,z;..."] [--legs_file FILE] [--json] [--png FILE] [limits ...]
//
// For each leg it asks the server for the map of the leg's reach in the next
// body frame (BODY_AT) and chooses where the foot goes (README.md).
// The connection flags are the client programs' (client/command_line.h; the
// token needs role read). Exit codes: 0 planned (a leg may still have found no foothold: see its
// outcome), 1 a map request or a write failed, 2 bad usage.

#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "client/command_line.h"
#include "client/map_request_builder.h"
#include "client/planner/step_plan_output.h"
#include "client/planner/step_planner.h"
#include "client/terrain_map_client.h"
#include "program/command_line.h"
#include "proto/conversions.h"

ABSL_FLAG(std::string, server, "", "Server address, host:port (required)");
ABSL_FLAG(std::string, body_pose, "",
          "The body pose now, \"x,y,z,yaw_deg\" in the world frame; empty: the newest "
          "stored frame's");
ABSL_FLAG(std::string, next_body_pose, "",
          "The body pose after the step, \"x,y,z,yaw_deg\" in the world frame (or --advance_m)");
ABSL_FLAG(double, advance_m, 0.0,
          "Instead of --next_body_pose: the body moves this far forward (metres, along its x)");
ABSL_FLAG(double, turn_deg, 0.0, "With --advance_m: and turns this much left (degrees)");
ABSL_FLAG(std::string, feet, "",
          "Where the feet stand now, \"x,y,z;...\" in the current body frame, one per leg; "
          "empty: at their nominal places on the mapped ground");
ABSL_FLAG(std::string, legs_file, "",
          "Leg layout, one \"name x_m y_m half_x_m half_y_m\" a line (body frame); empty: "
          "the six-legged default (README.md)");
ABSL_FLAG(bool, json, false, "Print the plan as JSON instead of text");
ABSL_FLAG(std::string, png, "", "Also draw the candidates on the legs' maps in this PNG");
ABSL_FLAG(double, resolution, 0.05, "Cell edge of the legs' maps, metres");
ABSL_FLAG(double, foot_diameter_m, 0.30, "Diameter of the foot, metres");
ABSL_FLAG(double, max_slope_deg, 20.0, "Steepest ground under a foot, degrees");
ABSL_FLAG(double, max_roughness_m, 0.03, "Roughest ground under a foot (RMS off its plane)");
ABSL_FLAG(double, max_residual_m, 0.08,
          "Largest height of a cell under a foot off its plane (an edge, a rock)");
ABSL_FLAG(double, clearance_m, 0.10, "Distance kept from OCCLUDED and UNKNOWN cells");
ABSL_FLAG(double, min_foot_spacing_m, 0.45,
          "Least distance between the centres of two feet placed in one step");
ABSL_FLAG(double, cost_per_m_off_nominal, 0.05,
          "Metres of height change worth one metre off the nominal foot place");
ABSL_FLAG(std::string, policy, "newest", "Map policy: newest | fused");
ABSL_FLAG(std::string, source_id, "", "Only frames of this source; empty: every source");
ABSL_FLAG(double, deadline_s, 10.0, "Deadline of each map request, seconds");
ABSL_FLAG(double, wait_s, 10.0, "Wait this long for the server to answer");

namespace locus::planner {
namespace {

using client::kExitFailure;
using client::kExitOk;
using client::kExitUsage;

constexpr char kUsage[] =
    "locus-planner --server ADDR [--body_pose x,y,z,yaw_deg] (--next_body_pose x,y,z,yaw_deg | "
    "--advance_m D [--turn_deg T]) [--feet \"x,y,z;...\"] [--legs_file FILE] [--json] [--png FILE] "
    "[--resolution M] "
    "[--foot_diameter_m M] [--max_slope_deg D] [--max_roughness_m M] [--max_residual_m M] "
    "[--clearance_m M] "
    "[--policy newest|fused] [--source_id ID] [--tls_ca FILE] [--tls_cert FILE --tls_key FILE] "
    "[--token_file FILE]";

const program::ProgramInfo& Info() {
  static const program::ProgramInfo info{
      .name = "locus-planner",
      .usage = kUsage,
      .flag_sources = {"client/planner/main_planner.cc", "client/command_line.cc"}};
  return info;
}

int UsageError(const absl::Status& status) {
  return program::PrintUsageError(Info(), status.message());
}

// Exit 1, logged as the error event "failed" (what, status).
int Failure(const std::string& what, const absl::Status& status) {
  return program::LogFailure(what, status);
}

absl::StatusOr<core::Pose3> PoseFlag(const std::string& text, const std::string& flag) {
  if (text.empty()) return absl::InvalidArgumentError(absl::StrCat(flag, ": required"));
  absl::StatusOr<v1::Pose> pose = client::ParsePoseFlag(text);
  if (!pose.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        flag, ": expected \"x,y,z,yaw_deg\" (metres in the world frame, degrees), got \"", text,
        "\""));
  }
  return proto::PoseFromProto(*pose, flag);
}

// "x,y,z;..." -> one point per leg.
absl::StatusOr<std::vector<Eigen::Vector3d>> FeetFlag(const std::string& text, std::size_t legs) {
  std::vector<Eigen::Vector3d> feet;
  for (absl::string_view foot : absl::StrSplit(text, ';', absl::SkipWhitespace())) {
    const std::vector<absl::string_view> parts = absl::StrSplit(foot, ',');
    Eigen::Vector3d p;
    bool ok = parts.size() == 3;
    for (int i = 0; ok && i < 3; ++i) ok = absl::SimpleAtod(parts[i], &p[i]) && std::isfinite(p[i]);
    if (!ok) {
      return absl::InvalidArgumentError(
          absl::StrCat("--feet: expected \"x,y,z\" (metres, body frame), got \"", foot, "\""));
    }
    feet.push_back(p);
  }
  if (feet.size() != legs) {
    return absl::InvalidArgumentError(
        absl::StrCat("--feet: ", feet.size(), " feet given for ", legs, " legs"));
  }
  return feet;
}

absl::StatusOr<FootholdLimits> LimitsFromFlags() {
  FootholdLimits limits;
  limits.foot_diameter_m = absl::GetFlag(FLAGS_foot_diameter_m);
  limits.max_slope_rad = absl::GetFlag(FLAGS_max_slope_deg) * std::numbers::pi / 180.0;
  limits.max_roughness_m = absl::GetFlag(FLAGS_max_roughness_m);
  limits.max_residual_m = absl::GetFlag(FLAGS_max_residual_m);
  limits.clearance_m = absl::GetFlag(FLAGS_clearance_m);
  limits.min_foot_spacing_m = absl::GetFlag(FLAGS_min_foot_spacing_m);
  limits.cost_per_m_off_nominal = absl::GetFlag(FLAGS_cost_per_m_off_nominal);
  if (absl::Status valid = limits.Validate("--"); !valid.ok()) return valid;
  return limits;
}

absl::StatusOr<StepRequest> RequestFromFlags() {
  StepRequest request;
  if (const std::string file = absl::GetFlag(FLAGS_legs_file); !file.empty()) {
    absl::StatusOr<std::vector<LegReach>> legs = LoadLegLayoutFile(file, "--legs_file");
    if (!legs.ok()) return absl::InvalidArgumentError(legs.status().message());
    request.legs = *std::move(legs);
  }
  absl::StatusOr<FootholdLimits> limits = LimitsFromFlags();
  if (!limits.ok()) return limits.status();
  request.limits = *limits;
  request.resolution_m = absl::GetFlag(FLAGS_resolution);
  if (!std::isfinite(request.resolution_m) || request.resolution_m <= 0.0) {
    return absl::InvalidArgumentError("--resolution: must be a finite number of metres > 0");
  }
  absl::StatusOr<v1::MapPolicy> policy = client::ParsePolicyFlag(absl::GetFlag(FLAGS_policy));
  if (!policy.ok()) return policy.status();
  request.policy = *policy;
  request.source_id = absl::GetFlag(FLAGS_source_id);
  const double deadline_s = absl::GetFlag(FLAGS_deadline_s);
  if (!std::isfinite(deadline_s) || deadline_s <= 0.0) {
    return absl::InvalidArgumentError("--deadline_s: must be finite and > 0");
  }
  request.deadline = absl::Seconds(deadline_s);
  return request;
}

// The motion of the step in the body frame (--advance_m, --turn_deg), or
// nullopt when --next_body_pose gives the next pose instead.
absl::StatusOr<std::optional<core::Pose3>> StepMotionFromFlags() {
  const double advance_m = absl::GetFlag(FLAGS_advance_m);
  const double turn_deg = absl::GetFlag(FLAGS_turn_deg);
  const bool next_given = !absl::GetFlag(FLAGS_next_body_pose).empty();
  if (!std::isfinite(advance_m) || !std::isfinite(turn_deg)) {
    return absl::InvalidArgumentError("--advance_m, --turn_deg: must be finite");
  }
  const bool motion_given = advance_m != 0.0 || turn_deg != 0.0;
  if (next_given == motion_given) {
    return absl::InvalidArgumentError(
        "--next_body_pose: give it or --advance_m / --turn_deg, not both nor neither");
  }
  if (next_given) return std::optional<core::Pose3>();
  return std::optional<core::Pose3>(core::PoseFromTranslationRpy(
      Eigen::Vector3d(advance_m, 0.0, 0.0), 0.0, 0.0, turn_deg * std::numbers::pi / 180.0));
}

int RunFromFlags() {
  const std::string server = absl::GetFlag(FLAGS_server);
  if (server.empty()) return UsageError(absl::InvalidArgumentError("--server: required"));
  std::optional<core::Pose3> body;
  if (const std::string pose = absl::GetFlag(FLAGS_body_pose); !pose.empty()) {
    absl::StatusOr<core::Pose3> parsed = PoseFlag(pose, "--body_pose");
    if (!parsed.ok()) return UsageError(parsed.status());
    body = *parsed;
  }
  absl::StatusOr<std::optional<core::Pose3>> motion = StepMotionFromFlags();
  if (!motion.ok()) return UsageError(motion.status());
  std::optional<core::Pose3> next;
  if (!motion->has_value()) {
    absl::StatusOr<core::Pose3> parsed =
        PoseFlag(absl::GetFlag(FLAGS_next_body_pose), "--next_body_pose");
    if (!parsed.ok()) return UsageError(parsed.status());
    next = *parsed;
  }
  absl::StatusOr<StepRequest> request = RequestFromFlags();
  if (!request.ok()) return UsageError(request.status());
  std::vector<Eigen::Vector3d> feet_in_body;
  if (const std::string feet = absl::GetFlag(FLAGS_feet); !feet.empty()) {
    absl::StatusOr<std::vector<Eigen::Vector3d>> parsed = FeetFlag(feet, request->legs.size());
    if (!parsed.ok()) return UsageError(parsed.status());
    feet_in_body = *std::move(parsed);
  }

  absl::StatusOr<std::unique_ptr<client::TerrainMapClient>> client =
      client::ConnectWithFlags(server);
  if (!client.ok()) return UsageError(client.status());
  if (absl::Status ready = (*client)->WaitForReady(absl::Seconds(absl::GetFlag(FLAGS_wait_s)));
      !ready.ok()) {
    return Failure(absl::StrCat("reaching ", server), ready);
  }
  if (!body) {
    absl::StatusOr<core::Pose3> newest = NewestBodyPose(**client, *request);
    if (!newest.ok()) return Failure("finding the newest body pose", newest.status());
    body = *newest;
  }
  request->next_body_in_world = next ? *next : *body * **motion;
  if (feet_in_body.empty()) {
    absl::StatusOr<std::vector<Eigen::Vector3d>> nominal =
        NominalFeetOnMappedGround(**client, *body, *request);
    if (!nominal.ok()) return Failure("finding the feet on the ground", nominal.status());
    feet_in_body = *std::move(nominal);
  }
  for (const Eigen::Vector3d& foot : feet_in_body) {
    request->feet_in_world_m.push_back(*body * foot);
  }
  absl::StatusOr<std::vector<LegPlan>> plans = PlanStep(**client, *request);
  if (!plans.ok()) return Failure("planning", plans.status());
  std::cout << (absl::GetFlag(FLAGS_json) ? StepPlanJson(*plans) : StepPlanText(*plans))
            << std::flush;
  if (const std::string png = absl::GetFlag(FLAGS_png); !png.empty()) {
    if (absl::Status written = WriteStepPlanPng(*plans, request->limits.foot_diameter_m, png);
        !written.ok()) {
      return Failure(absl::StrCat("writing --png ", png), written);
    }
  }
  return kExitOk;
}

int Main(int argc, char** argv) {
  const std::vector<std::string> positional = program::ParseProgramCommandLine(argc, argv, Info());
  if (!positional.empty()) {
    return UsageError(
        absl::InvalidArgumentError(absl::StrCat("unexpected argument \"", positional[0], "\"")));
  }
  return RunFromFlags();
}

}  // namespace
}  // namespace locus::planner

int main(int argc, char** argv) { return locus::planner::Main(argc, argv); }
