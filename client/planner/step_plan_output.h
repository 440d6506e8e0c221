#ifndef LOCUS_CLIENT_PLANNER_STEP_PLAN_OUTPUT_H_
#define LOCUS_CLIENT_PLANNER_STEP_PLAN_OUTPUT_H_

// A planned step for people (a line per leg, a PNG of the candidates) and
// for programs (JSON).

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/map_rendering.h"
#include "client/planner/step_planner.h"
#include "core/elevation_map.h"

namespace locus::planner {

// Candidate marks in the picture (BGR).
inline const cv::Vec3b kAcceptedBgr(0, 200, 0);       // green dot
inline const cv::Vec3b kRefusedBgr(0, 0, 220);        // red dot
inline const cv::Vec3b kChosenBgr(255, 255, 255);     // white foot circle, dark rim
inline const cv::Vec3b kCurrentFootBgr(255, 255, 0);  // cyan cross

// One line per leg: "front_left step x y z (world) dz 0.031 slope 3.2 deg ...".
std::string StepPlanText(const std::vector<LegPlan>& plans);

// {"legs": [{"leg": ..., "outcome": "step"|"hold"|"none", "foot_world_m":
// [x, y, z], "foot_body_m": [...], "current_foot_body_m": [...], "slope_deg",
// "roughness_m", "height_change_m", "stddev_m", "candidates", "verdicts":
// {name: count}}, ...]}. Numbers not meaningful for the outcome are null.
std::string StepPlanJson(const std::vector<LegPlan>& plans);

// The legs' maps on one grid (they share the next body frame and
// resolution, and cell corners sit on multiples of it). INVALID_ARGUMENT
// when there are none or they disagree.
absl::StatusOr<core::ElevationMap> MergeLegMaps(const std::vector<LegPlan>& plans);

// The merged map rendered, each leg's reach outlined, every candidate a dot
// (green accepted, red refused), the chosen foot a circle of its diameter
// and the current foot a cross.
absl::StatusOr<client::RenderedMap> RenderStepPlan(const std::vector<LegPlan>& plans,
                                                   double foot_diameter_m);

// Renders and writes the PNG; FAILED_PRECONDITION naming `path` when it
// cannot be written.
absl::Status WriteStepPlanPng(const std::vector<LegPlan>& plans, double foot_diameter_m,
                              const std::string& path);

}  // namespace locus::planner

#endif  // LOCUS_CLIENT_PLANNER_STEP_PLAN_OUTPUT_H_
