#ifndef LOCUS_CLIENT_PLANNER_LEG_LAYOUT_H_
#define LOCUS_CLIENT_PLANNER_LEG_LAYOUT_H_

// Where each leg of the robot can put its foot, relative to the body.

#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace locus::planner {

// One leg's reachable region: the rectangle nominal_xy_m +- half_extent_m in
// the body frame's x-y plane (x forward, y left), metres. The foot's centre
// may land anywhere inside it.
struct LegReach {
  std::string name;
  Eigen::Vector2d nominal_xy_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_extent_m = Eigen::Vector2d::Zero();

  Eigen::Vector2d min_xy_m() const { return nominal_xy_m - half_extent_m; }
  Eigen::Vector2d max_xy_m() const { return nominal_xy_m + half_extent_m; }
  // True when body-frame (x, y) lies inside the rectangle (borders included).
  bool Contains(const Eigen::Vector2d& xy_body_m) const;
};

// The Ambler-like hexapod of the simulator (sensor_bridge/sim/walk.h): feet
// nominally at x = +1.2, 0, -1.2 m and y = +-1.0 m, front, middle and rear
// pairs, left then right (the order of RobotState::legs), each reaching
// +-0.75 m along x and +-0.3 m along y.
std::vector<LegReach> DefaultHexapodLegs();

// Parses a leg layout: one leg a line, "name x_m y_m half_x_m half_y_m"
// (whitespace-separated; '#' starts a comment; blank lines ignored). Names
// are unique, non-empty; numbers finite, half extents > 0; at least one leg.
// INVALID_ARGUMENT naming `field` and the line otherwise.
absl::StatusOr<std::vector<LegReach>> ParseLegLayout(absl::string_view text,
                                                     absl::string_view field);

// Reads and parses a layout file. NOT_FOUND naming `field` and the path when
// it cannot be read; INVALID_ARGUMENT as ParseLegLayout.
absl::StatusOr<std::vector<LegReach>> LoadLegLayoutFile(const std::string& path,
                                                        absl::string_view field);

}  // namespace locus::planner

#endif  // LOCUS_CLIENT_PLANNER_LEG_LAYOUT_H_
