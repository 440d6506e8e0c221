#include "client/planner/foothold_planner.h"

#include <cmath>
#include <numbers>
#include <utility>

#include "absl/strings/str_cat.h"

namespace locus::planner {
namespace {

absl::Status FieldError(absl::string_view prefix, absl::string_view field, absl::string_view rule,
                        double value) {
  return absl::InvalidArgumentError(
      absl::StrCat(prefix, field, ": must be ", rule, ", got ", value));
}

Verdict Judge(const FootDisc& disc, const Eigen::Vector2d& xy_m, const FootholdLimits& limits,
              const std::vector<Eigen::Vector2d>& other_feet_xy_m) {
  if (!disc.all_known()) return Verdict::kNotKnownUnderFoot;
  if (!disc.clear) return Verdict::kNearUnknown;
  if (!(disc.slope_rad <= limits.max_slope_rad)) return Verdict::kTooSteep;
  if (!(disc.roughness_m <= limits.max_roughness_m) ||
      !(disc.max_residual_m <= limits.max_residual_m)) {
    return Verdict::kTooRough;
  }
  for (const Eigen::Vector2d& other : other_feet_xy_m) {
    if ((other - xy_m).norm() < limits.min_foot_spacing_m) return Verdict::kNearOtherFoot;
  }
  return Verdict::kAccepted;
}

// Index range [lo, hi] of the cells whose centres lie in [min_m, max_m].
std::pair<int, int> CentresWithin(double min_m, double max_m, double origin_m, double res, int n) {
  const int lo = std::max(0, static_cast<int>(std::ceil((min_m - origin_m) / res - 0.5)));
  const int hi = std::min(n - 1, static_cast<int>(std::floor((max_m - origin_m) / res - 0.5)));
  return {lo, hi};
}

}  // namespace

absl::Status FootholdLimits::Validate(absl::string_view prefix) const {
  if (!std::isfinite(foot_diameter_m) || foot_diameter_m <= 0.0) {
    return FieldError(prefix, "foot_diameter_m", "finite and > 0", foot_diameter_m);
  }
  if (!std::isfinite(max_slope_rad) || max_slope_rad <= 0.0 ||
      max_slope_rad >= 0.5 * std::numbers::pi) {
    return FieldError(prefix, "max_slope_deg", "in (0, 90)",
                      max_slope_rad * 180.0 / std::numbers::pi);
  }
  if (!std::isfinite(max_roughness_m) || max_roughness_m <= 0.0) {
    return FieldError(prefix, "max_roughness_m", "finite and > 0", max_roughness_m);
  }
  if (!std::isfinite(max_residual_m) || max_residual_m <= 0.0) {
    return FieldError(prefix, "max_residual_m", "finite and > 0", max_residual_m);
  }
  if (!std::isfinite(clearance_m) || clearance_m < 0.0) {
    return FieldError(prefix, "clearance_m", "finite and >= 0", clearance_m);
  }
  if (!std::isfinite(min_foot_spacing_m) || min_foot_spacing_m < 0.0) {
    return FieldError(prefix, "min_foot_spacing_m", "finite and >= 0", min_foot_spacing_m);
  }
  if (!std::isfinite(cost_per_m_off_nominal) || cost_per_m_off_nominal < 0.0) {
    return FieldError(prefix, "cost_per_m_off_nominal", "finite and >= 0", cost_per_m_off_nominal);
  }
  return absl::OkStatus();
}

const char* VerdictName(Verdict verdict) {
  switch (verdict) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kNotKnownUnderFoot:
      return "not_known_under_foot";
    case Verdict::kNearUnknown:
      return "near_unknown";
    case Verdict::kTooSteep:
      return "too_steep";
    case Verdict::kTooRough:
      return "too_rough";
    case Verdict::kNearOtherFoot:
      return "near_other_foot";
  }
  return "?";
}

FootholdSearch SearchFoothold(const core::ElevationMap& map, const Eigen::Vector2d& reach_min_m,
                              const Eigen::Vector2d& reach_max_m,
                              const Eigen::Vector3d& current_foot_m,
                              const Eigen::Vector2d& nominal_xy_m, const FootholdLimits& limits,
                              const std::vector<Eigen::Vector2d>& other_feet_xy_m) {
  const core::GridGeometry& grid = map.grid;
  const auto [c0, c1] = CentresWithin(reach_min_m.x(), reach_max_m.x(), grid.origin_m.x(),
                                      grid.resolution_m, grid.cols);
  const auto [r0, r1] = CentresWithin(reach_min_m.y(), reach_max_m.y(), grid.origin_m.y(),
                                      grid.resolution_m, grid.rows);
  FootholdSearch search;
  for (int row = r0; row <= r1; ++row) {
    for (int col = c0; col <= c1; ++col) {
      Candidate c;
      c.row = row;
      c.col = col;
      c.xy_m = grid.CellCenter(row, col);
      c.disc = MeasureFootDisc(map, row, col, 0.5 * limits.foot_diameter_m, limits.clearance_m);
      c.verdict = Judge(c.disc, c.xy_m, limits, other_feet_xy_m);
      ++search.verdict_counts[static_cast<int>(c.verdict)];
      if (c.verdict == Verdict::kAccepted) {
        c.height_change_m = std::abs(c.disc.height_m - current_foot_m.z());
        c.cost = c.height_change_m + limits.cost_per_m_off_nominal * (c.xy_m - nominal_xy_m).norm();
        if (!search.best || c.cost < search.candidates[*search.best].cost) {
          search.best = search.candidates.size();
        }
      }
      search.candidates.push_back(std::move(c));
    }
  }
  return search;
}

}  // namespace locus::planner
