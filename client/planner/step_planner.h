#ifndef LOCUS_CLIENT_PLANNER_STEP_PLANNER_H_
#define LOCUS_CLIENT_PLANNER_STEP_PLANNER_H_

// One step of the walk: for each leg, the map of its reach at the next body
// pose from a Locus server, and the foothold chosen on it.

#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/planner/foothold_planner.h"
#include "client/planner/leg_layout.h"
#include "client/terrain_map_client.h"
#include "core/elevation_map.h"
#include "core/pose.h"
#include "locus/v1/elevation_map.pb.h"

namespace locus::planner {

struct StepRequest {
  core::Pose3 next_body_in_world = core::Pose3::Identity();
  // Where each foot stands now (world frame, metres), one per leg.
  std::vector<Eigen::Vector3d> feet_in_world_m;
  std::vector<LegReach> legs = DefaultHexapodLegs();
  FootholdLimits limits;
  double resolution_m = 0.05;
  v1::MapPolicy policy = v1::MAP_POLICY_NEWEST;
  std::string source_id;                        // empty: every source
  absl::Duration deadline = absl::Seconds(10);  // of each map request
};

enum class LegOutcome {
  kStep,  // a foothold was chosen: the foot moves there
  kHold,  // none, but the current foot stays inside the reach: it stays
  kNone,  // none, and the current foot leaves the reach
};

// "step", "hold", "none".
const char* LegOutcomeName(LegOutcome outcome);

struct LegPlan {
  LegReach leg;
  LegOutcome outcome = LegOutcome::kNone;
  core::ElevationMap map;  // the leg's map, in the next body frame
  FootholdSearch search;
  // The current foot in the next body frame.
  Eigen::Vector3d current_foot_m = Eigen::Vector3d::Zero();
  // Where the foot is to stand (step: the foothold's centre at its plane's
  // height; hold: the current foot), next body frame and world. Meaningless
  // for kNone.
  Eigen::Vector3d foot_in_body_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d foot_in_world_m = Eigen::Vector3d::Zero();
};

// The BODY_AT request of one leg's reach at `next_body_in_world`: the reach
// rectangle grown by the foot's radius, the clearance and one cell.
v1::MapRequest LegMapRequest(const LegReach& leg, const StepRequest& request);

// Plans every leg in request.legs order, each foot kept apart from those
// placed before it. INVALID_ARGUMENT naming the field
// when the limits, the resolution or the number of feet are wrong; a map
// request's failure as the client returns it (with the leg named).
absl::StatusOr<std::vector<LegPlan>> PlanStep(client::TerrainMapClient& client,
                                              const StepRequest& request);

// The body pose of the newest stored frame (of request.source_id): the
// frame of a BODY_CURRENT map of the first leg's reach. The server's
// status when it has none (FAILED_PRECONDITION).
absl::StatusOr<core::Pose3> NewestBodyPose(client::TerrainMapClient& client,
                                           const StepRequest& request);

// The feet at their nominal places (request.legs) under the body at
// `body_in_world`, each at the height of the plane fitted to the mapped
// ground under it: body frame. FAILED_PRECONDITION naming the leg when a
// cell under a nominal foot is not KNOWN; map request failures as PlanStep.
absl::StatusOr<std::vector<Eigen::Vector3d>> NominalFeetOnMappedGround(
    client::TerrainMapClient& client, const core::Pose3& body_in_world, const StepRequest& request);

// Plans one leg on a map already at hand (the map of LegMapRequest), its
// foot kept request.limits.min_foot_spacing_m from `placed_feet_in_world_m`
// (the feet of the legs planned before it in this step).
LegPlan PlanLegOnMap(const LegReach& leg, core::ElevationMap map,
                     const Eigen::Vector3d& foot_in_world_m, const StepRequest& request,
                     const std::vector<Eigen::Vector3d>& placed_feet_in_world_m = {});

}  // namespace locus::planner

#endif  // LOCUS_CLIENT_PLANNER_STEP_PLANNER_H_
