#ifndef LOCUS_TESTS_CLIENT_PLANNER_FOOTHOLD_TRUTH_H_
#define LOCUS_TESTS_CLIENT_PLANNER_FOOTHOLD_TRUTH_H_

// The simulator's ground truth under a round foot on the obstacle course:
// what a foothold is checked against.

#include "Eigen/Core"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/obstacle_course.h"

namespace locus::planner::testing {

struct FootTruth {
  double height_m = 0.0;        // the true surface at the foot's centre (world z)
  double slope_rad = 0.0;       // tilt of the plane fitted to the true surface under the foot
  double height_range_m = 0.0;  // highest minus lowest true surface point under the foot
  // Part of the foot over the ditch (depth > 0) and part not, or any of it
  // on a wall (0 < depth < the ditch's depth).
  bool on_ditch_wall = false;
  // Part of the foot on a boulder (the boulder's surface is the terrain's
  // there) and part off it.
  bool on_boulder_edge = false;
};

// Samples the disc of `radius_m` about world `centre_m` every centimetre.
FootTruth MeasureFootTruth(const sim::ObstacleCourseLayout& layout, const sim::HeightField& terrain,
                           const Eigen::Vector2d& centre_m, double radius_m);

}  // namespace locus::planner::testing

#endif  // LOCUS_TESTS_CLIENT_PLANNER_FOOTHOLD_TRUTH_H_
