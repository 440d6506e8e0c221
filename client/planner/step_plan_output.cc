#include "client/planner/step_plan_output.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/file_output.h"
#include "client/json_string.h"

namespace locus::planner {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::string Number(double value) {
  if (!std::isfinite(value)) return "null";
  return absl::StrFormat("%.6g", value);
}

std::string Vector(const Eigen::Vector3d& v) {
  return absl::StrCat("[", Number(v.x()), ", ", Number(v.y()), ", ", Number(v.z()), "]");
}

cv::Scalar ToScalar(const cv::Vec3b& bgr) { return cv::Scalar(bgr[0], bgr[1], bgr[2]); }

std::string LegJson(const LegPlan& plan) {
  const Candidate* chosen = plan.search.chosen();
  const bool placed = plan.outcome != LegOutcome::kNone;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> verdicts;
  verdicts.reserve(kVerdictCount);
  for (int v = 0; v < kVerdictCount; ++v) {
    verdicts.push_back(absl::StrCat(client::JsonString(VerdictName(static_cast<Verdict>(v))), ": ",
                                    plan.search.verdict_counts[v]));
  }
  return absl::StrCat(
      "{\"leg\": ", client::JsonString(plan.leg.name),
      ", \"outcome\": ", client::JsonString(LegOutcomeName(plan.outcome)),
      ", \"foot_world_m\": ", placed ? Vector(plan.foot_in_world_m) : "null",
      ", \"foot_body_m\": ", placed ? Vector(plan.foot_in_body_m) : "null",
      ", \"current_foot_body_m\": ", Vector(plan.current_foot_m),
      ", \"slope_deg\": ", Number(chosen ? chosen->disc.slope_rad * kDegPerRad : nan),
      ", \"roughness_m\": ", Number(chosen ? chosen->disc.roughness_m : nan),
      ", \"height_change_m\": ", Number(chosen ? chosen->height_change_m : nan),
      ", \"stddev_m\": ", Number(chosen ? chosen->disc.stddev_m : nan),
      ", \"candidates\": ", plan.search.candidates.size(), ", \"verdicts\": {",
      absl::StrJoin(verdicts, ", "), "}}");
}

// Copies `from` into `to` where their grids overlap (same resolution and
// cell corners).
void Paste(const core::ElevationMap& from, core::ElevationMap& to) {
  const double res = to.grid.resolution_m;
  const int dc =
      static_cast<int>(std::lround((from.grid.origin_m.x() - to.grid.origin_m.x()) / res));
  const int dr =
      static_cast<int>(std::lround((from.grid.origin_m.y() - to.grid.origin_m.y()) / res));
  for (int r = 0; r < from.grid.rows; ++r) {
    for (int c = 0; c < from.grid.cols; ++c) {
      const std::size_t i = from.grid.Index(r, c);
      if (from.LabelAt(i) == core::CellLabel::kUnknown) continue;
      const std::size_t j = to.grid.Index(r + dr, c + dc);
      to.elevation_m[j] = from.elevation_m[i];
      to.upper_bound_m[j] = from.upper_bound_m[i];
      to.stddev_m[j] = from.stddev_m[i];
      to.label[j] = from.label[i];
    }
  }
}

}  // namespace

std::string StepPlanText(const std::vector<LegPlan>& plans) {
  std::string out;
  for (const LegPlan& plan : plans) {
    absl::StrAppend(&out, plan.leg.name, " ", LegOutcomeName(plan.outcome));
    if (plan.outcome != LegOutcome::kNone) {
      const Eigen::Vector3d& f = plan.foot_in_world_m;
      absl::StrAppendFormat(&out, " world (%.3f, %.3f, %.3f) m", f.x(), f.y(), f.z());
    }
    if (const Candidate* c = plan.search.chosen()) {
      absl::StrAppendFormat(&out, ", height change %.3f m, slope %.1f deg, roughness %.3f m",
                            c->height_change_m, c->disc.slope_rad * kDegPerRad,
                            c->disc.roughness_m);
    }
    const int accepted = plan.search.verdict_counts[static_cast<int>(Verdict::kAccepted)];
    absl::StrAppend(&out, "; ", accepted, " of ", plan.search.candidates.size(),
                    " candidates accepted\n");
  }
  return out;
}

std::string StepPlanJson(const std::vector<LegPlan>& plans) {
  std::vector<std::string> legs;
  legs.reserve(plans.size());
  for (const LegPlan& plan : plans) legs.push_back(LegJson(plan));
  return absl::StrCat("{\"legs\": [\n  ", absl::StrJoin(legs, ",\n  "), "\n]}\n");
}

absl::StatusOr<core::ElevationMap> MergeLegMaps(const std::vector<LegPlan>& plans) {
  if (plans.empty()) return absl::InvalidArgumentError("plans: no legs");
  const core::ElevationMap& first = plans.front().map;
  const double res = first.grid.resolution_m;
  Eigen::Vector2d lo = first.grid.origin_m;
  Eigen::Vector2d hi = lo;
  for (const LegPlan& plan : plans) {
    const core::GridGeometry& g = plan.map.grid;
    if (g.resolution_m != res || !plan.map.map_in_world.isApprox(first.map_in_world)) {
      return absl::InvalidArgumentError("plans: the legs' maps differ in frame or resolution");
    }
    lo = lo.cwiseMin(g.origin_m);
    hi = hi.cwiseMax(g.origin_m + Eigen::Vector2d(g.cols * res, g.rows * res));
  }
  core::GridGeometry grid;
  grid.origin_m = lo;
  grid.resolution_m = res;
  grid.cols = static_cast<int>(std::lround((hi.x() - lo.x()) / res));
  grid.rows = static_cast<int>(std::lround((hi.y() - lo.y()) / res));
  core::ElevationMap merged = core::ElevationMap::AllUnknown(grid, first.map_in_world);
  for (const LegPlan& plan : plans) Paste(plan.map, merged);
  merged.CountLabels();
  return merged;
}

absl::StatusOr<client::RenderedMap> RenderStepPlan(const std::vector<LegPlan>& plans,
                                                   double foot_diameter_m) {
  absl::StatusOr<core::ElevationMap> merged = MergeLegMaps(plans);
  if (!merged.ok()) return merged.status();
  client::RenderOptions options;
  options.title = "locus-planner: foothold candidates in the next body frame";
  options.robot = client::MapPose2{};  // the next body pose: the map frame's origin
  absl::StatusOr<client::RenderedMap> rendered = client::RenderElevationMap(*merged, options);
  if (!rendered.ok()) return rendered.status();
  cv::Mat& image = rendered->image;
  const core::GridGeometry& grid = merged->grid;
  const int dot_px = std::max(1, rendered->cell_px / 4);
  const int foot_px =
      static_cast<int>(std::lround(0.5 * foot_diameter_m / grid.resolution_m * rendered->cell_px));
  for (const LegPlan& plan : plans) {
    cv::rectangle(image, rendered->MapPointPixel(grid, plan.leg.min_xy_m()),
                  rendered->MapPointPixel(grid, plan.leg.max_xy_m()), cv::Scalar(255, 255, 255));
    for (const Candidate& c : plan.search.candidates) {
      const cv::Vec3b& colour = c.verdict == Verdict::kAccepted ? kAcceptedBgr : kRefusedBgr;
      cv::circle(image, rendered->MapPointPixel(grid, c.xy_m), dot_px, ToScalar(colour),
                 cv::FILLED);
    }
    const cv::Point current = rendered->MapPointPixel(grid, plan.current_foot_m.head<2>());
    cv::drawMarker(image, current, ToScalar(kCurrentFootBgr), cv::MARKER_CROSS, 3 * foot_px / 2, 2);
    if (const Candidate* chosen = plan.search.chosen()) {
      const cv::Point centre = rendered->MapPointPixel(grid, chosen->xy_m);
      cv::circle(image, centre, foot_px, cv::Scalar(0, 0, 0), 4);
      cv::circle(image, centre, foot_px, ToScalar(kChosenBgr), 2);
    }
  }
  return rendered;
}

absl::Status WriteStepPlanPng(const std::vector<LegPlan>& plans, double foot_diameter_m,
                              const std::string& path) {
  absl::StatusOr<client::RenderedMap> rendered = RenderStepPlan(plans, foot_diameter_m);
  if (!rendered.ok()) return rendered.status();
  return client::WritePngFile(rendered->image, path);
}

}  // namespace locus::planner
