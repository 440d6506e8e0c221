#ifndef LOCUS_CLIENT_PLANNER_FOOTHOLD_PLANNER_H_
#define LOCUS_CLIENT_PLANNER_FOOTHOLD_PLANNER_H_

// Chooses a foothold for one leg on an elevation map: no network, no
// storage, so it is tested on generated terrain whose truth is known.

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "client/planner/foot_disc.h"
#include "core/elevation_map.h"

namespace locus::planner {

struct FootholdLimits {
  double foot_diameter_m = 0.30;
  // Tilt of the plane fitted to the cells under the foot.
  double max_slope_rad = 20.0 * 3.14159265358979323846 / 180.0;
  // RMS residual of that plane: rough ground under the foot.
  double max_roughness_m = 0.03;
  // Largest residual of a cell: an edge or a rock under part of the foot.
  double max_residual_m = 0.08;
  // No OCCLUDED or UNKNOWN cell within this distance of the foot's rim.
  double clearance_m = 0.10;
  // Least distance between the centres of two feet placed in one step, so
  // legs whose reaches overlap do not land on one another.
  double min_foot_spacing_m = 0.45;
  // Cost of a candidate: |height change from the current foot| (metres) plus
  // this many metres per metre the foot lands away from its nominal place,
  // so that among equal heights the foot keeps to the middle of its reach.
  double cost_per_m_off_nominal = 0.05;

  // OK when the diameter > 0, 0 < max slope < 90 degrees, roughness and
  // residual > 0,
  // clearance >= 0, cost weight >= 0, all finite; INVALID_ARGUMENT naming
  // the field (with `prefix`, e.g. "--") otherwise.
  absl::Status Validate(absl::string_view prefix = "") const;
};

// Why a candidate is refused, or kAccepted.
enum class Verdict {
  kAccepted,
  kNotKnownUnderFoot,  // an OCCLUDED or UNKNOWN cell (or the map's edge) under the foot
  kNearUnknown,        // such a cell within the clearance of the foot's rim
  kTooSteep,
  kTooRough,       // the RMS or the largest residual beyond its limit
  kNearOtherFoot,  // good ground, but within min_foot_spacing_m of another foot
};
inline constexpr int kVerdictCount = 6;

// "accepted", "not_known_under_foot", "near_unknown", "too_steep", "too_rough",
// "near_other_foot".
const char* VerdictName(Verdict verdict);

struct Candidate {
  int row = 0;
  int col = 0;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();  // the cell's centre, map frame
  FootDisc disc;
  Verdict verdict = Verdict::kNotKnownUnderFoot;
  double height_change_m = 0.0;  // |disc.height_m - current foot z|, accepted only
  double cost = 0.0;             // accepted only
};

struct FootholdSearch {
  std::vector<Candidate> candidates;  // every cell centre inside the reach, row-major
  std::optional<std::size_t> best;    // index of the least-cost accepted candidate
  std::array<int, kVerdictCount> verdict_counts{};

  const Candidate* chosen() const { return best ? &candidates[*best] : nullptr; }
};

// Examines every cell of `map` whose centre lies in the rectangle
// [reach_min_m, reach_max_m] (map frame) as the centre of a foot of
// limits.foot_diameter_m: refused when a cell under it is not KNOWN, when an
// OCCLUDED or UNKNOWN cell lies within limits.clearance_m of its rim, or
// when the plane fitted to the cells under it is steeper or rougher than
// the limits, or when its centre lies within limits.min_foot_spacing_m of
// one of `other_feet_xy_m` (map frame); otherwise costed by its height change from
// `current_foot_m` (map frame, z along the map's z) and its distance from
// `nominal_xy_m`, the least cost chosen (ties: the first, row-major). Give
// a map reaching limits.foot_diameter_m / 2 + clearance_m beyond the reach:
// cells off the map count as UNKNOWN. `limits` must be valid.
FootholdSearch SearchFoothold(const core::ElevationMap& map, const Eigen::Vector2d& reach_min_m,
                              const Eigen::Vector2d& reach_max_m,
                              const Eigen::Vector3d& current_foot_m,
                              const Eigen::Vector2d& nominal_xy_m, const FootholdLimits& limits,
                              const std::vector<Eigen::Vector2d>& other_feet_xy_m = {});

}  // namespace locus::planner

#endif  // LOCUS_CLIENT_PLANNER_FOOTHOLD_PLANNER_H_
