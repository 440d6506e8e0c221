#include "client/planner/step_planner.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "proto/conversions.h"

namespace locus::planner {

const char* LegOutcomeName(LegOutcome outcome) {
  switch (outcome) {
    case LegOutcome::kStep:
      return "step";
    case LegOutcome::kHold:
      return "hold";
    case LegOutcome::kNone:
      return "none";
  }
  return "?";
}

v1::MapRequest LegMapRequest(const LegReach& leg, const StepRequest& request) {
  const double margin =
      0.5 * request.limits.foot_diameter_m + request.limits.clearance_m + request.resolution_m;
  const Eigen::Vector2d lo = leg.min_xy_m() - Eigen::Vector2d::Constant(margin);
  const Eigen::Vector2d hi = leg.max_xy_m() + Eigen::Vector2d::Constant(margin);
  v1::MapRequest map_request;
  for (const Eigen::Vector2d& corner :
       {lo, Eigen::Vector2d(hi.x(), lo.y()), hi, Eigen::Vector2d(lo.x(), hi.y())}) {
    v1::Point2* vertex = map_request.add_polygon();
    vertex->set_x_m(corner.x());
    vertex->set_y_m(corner.y());
  }
  map_request.set_resolution_m(request.resolution_m);
  map_request.set_reference_frame(v1::REFERENCE_FRAME_BODY_AT);
  proto::PoseToProto(request.next_body_in_world, map_request.mutable_pose_in_world());
  map_request.set_policy(request.policy);
  map_request.set_source_id(request.source_id);
  return map_request;
}

LegPlan PlanLegOnMap(const LegReach& leg, core::ElevationMap map,
                     const Eigen::Vector3d& foot_in_world_m, const StepRequest& request,
                     const std::vector<Eigen::Vector3d>& placed_feet_in_world_m) {
  LegPlan plan;
  plan.leg = leg;
  plan.map = std::move(map);
  const core::Pose3 world_in_body = request.next_body_in_world.inverse();
  plan.current_foot_m = world_in_body * foot_in_world_m;
  // The map frame is the next body frame (BODY_AT): its x-y is the reach's.
  const core::Pose3 world_in_map = plan.map.map_in_world.inverse();
  const Eigen::Vector3d foot_in_map = world_in_map * foot_in_world_m;
  std::vector<Eigen::Vector2d> other_feet;
  other_feet.reserve(placed_feet_in_world_m.size());
  for (const Eigen::Vector3d& placed : placed_feet_in_world_m) {
    other_feet.push_back((world_in_map * placed).head<2>());
  }
  plan.search = SearchFoothold(plan.map, leg.min_xy_m(), leg.max_xy_m(), foot_in_map,
                               leg.nominal_xy_m, request.limits, other_feet);
  if (const Candidate* chosen = plan.search.chosen()) {
    plan.outcome = LegOutcome::kStep;
    const Eigen::Vector3d in_map(chosen->xy_m.x(), chosen->xy_m.y(), chosen->disc.height_m);
    plan.foot_in_world_m = plan.map.map_in_world * in_map;
    plan.foot_in_body_m = world_in_body * plan.foot_in_world_m;
  } else if (leg.Contains(plan.current_foot_m.head<2>())) {
    plan.outcome = LegOutcome::kHold;
    plan.foot_in_world_m = foot_in_world_m;
    plan.foot_in_body_m = plan.current_foot_m;
  }
  return plan;
}

namespace {

absl::StatusOr<core::ElevationMap> LegMap(client::TerrainMapClient& client, const LegReach& leg,
                                          const StepRequest& request) {
  absl::StatusOr<client::ElevationMapReply> reply =
      client.GetElevationMap(LegMapRequest(leg, request), request.deadline);
  if (!reply.ok()) {
    return absl::Status(reply.status().code(),
                        absl::StrCat("leg ", leg.name, ": ", reply.status().message()));
  }
  return std::move(reply->map);
}

}  // namespace

absl::StatusOr<core::Pose3> NewestBodyPose(client::TerrainMapClient& client,
                                           const StepRequest& request) {
  if (request.legs.empty()) return absl::InvalidArgumentError("legs: none");
  v1::MapRequest body = LegMapRequest(request.legs.front(), request);
  body.set_reference_frame(v1::REFERENCE_FRAME_BODY_CURRENT);
  body.clear_pose_in_world();
  body.set_max_images(1);
  absl::StatusOr<client::ElevationMapReply> reply = client.GetElevationMap(body, request.deadline);
  if (!reply.ok()) return reply.status();
  return reply->map.map_in_world;
}

absl::StatusOr<std::vector<Eigen::Vector3d>> NominalFeetOnMappedGround(
    client::TerrainMapClient& client, const core::Pose3& body_in_world,
    const StepRequest& request) {
  StepRequest now = request;
  now.next_body_in_world = body_in_world;
  std::vector<Eigen::Vector3d> feet;
  for (const LegReach& leg : request.legs) {
    absl::StatusOr<core::ElevationMap> map = LegMap(client, leg, now);
    if (!map.ok()) return map.status();
    const Eigen::Vector2d cell = (leg.nominal_xy_m - map->grid.origin_m) / map->grid.resolution_m;
    const FootDisc disc = MeasureFootDisc(*map, static_cast<int>(std::floor(cell.y())),
                                          static_cast<int>(std::floor(cell.x())),
                                          0.5 * request.limits.foot_diameter_m, 0.0);
    if (!disc.all_known()) {
      return absl::FailedPreconditionError(
          absl::StrCat("leg ", leg.name, ": the ground under its nominal foot is not all KNOWN (",
                       disc.known_cells, " of ", disc.cells, " cells); give --feet"));
    }
    feet.emplace_back(leg.nominal_xy_m.x(), leg.nominal_xy_m.y(), disc.height_m);
  }
  return feet;
}

absl::StatusOr<std::vector<LegPlan>> PlanStep(client::TerrainMapClient& client,
                                              const StepRequest& request) {
  if (absl::Status valid = request.limits.Validate(); !valid.ok()) return valid;
  if (!std::isfinite(request.resolution_m) || request.resolution_m <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("resolution_m: must be finite and > 0, got ", request.resolution_m));
  }
  if (request.feet_in_world_m.size() != request.legs.size()) {
    return absl::InvalidArgumentError(absl::StrCat("feet_in_world_m: ", request.legs.size(),
                                                   " legs but ", request.feet_in_world_m.size(),
                                                   " feet"));
  }
  std::vector<LegPlan> plans;
  std::vector<Eigen::Vector3d> placed;
  for (std::size_t i = 0; i < request.legs.size(); ++i) {
    const LegReach& leg = request.legs[i];
    absl::StatusOr<core::ElevationMap> map = LegMap(client, leg, request);
    if (!map.ok()) return map.status();
    plans.push_back(
        PlanLegOnMap(leg, *std::move(map), request.feet_in_world_m[i], request, placed));
    if (plans.back().outcome != LegOutcome::kNone) placed.push_back(plans.back().foot_in_world_m);
  }
  return plans;
}

}  // namespace locus::planner
