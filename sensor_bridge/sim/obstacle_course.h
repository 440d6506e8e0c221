#ifndef LOCUS_SENSOR_BRIDGE_SIM_OBSTACLE_COURSE_H_
#define LOCUS_SENSOR_BRIDGE_SIM_OBSTACLE_COURSE_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "Eigen/Core"
#include "sensor_bridge/sim/height_field.h"
#include "sensor_bridge/sim/plane_waves.h"

namespace locus::sim {

// The paper's indoor obstacle course (section 5.1) as a list of features with
// known geometry, so tests can compare maps against the truth. All positions
// are world x, y (metres); the default walk starts at the origin heading +x.

// A boulder: the cap of a superellipsoid
//   (|u| / (length/2))^e + (|v| / (width/2))^e + (|z| / height)^e = 1,
// with (u, v) the footprint coordinates along its long and short axes,
// standing on the sand height at its centre. Steep-sided (vertical at the
// rim) with a rounded top; larger exponents are boxier.
struct Boulder {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double height_m = 1.0;  // top above the sand at the centre
  double length_m = 2.0;  // footprint extent along the long axis
  double width_m = 2.0;   // footprint extent along the short axis
  double yaw_rad = 0.0;   // direction of the long axis, from +x towards +y
  double exponent = 2.0;  // e >= 2

  // Height (metres) of the boulder's surface above its base at (x, y), or
  // nullopt outside its footprint.
  std::optional<double> HeightAboveBase(double x_m, double y_m) const;
  // Radius (metres) of a circle about the centre containing the footprint.
  double FootprintRadiusM() const;
};

// A trench with steep walls across the walk, running along y.
struct Ditch {
  double center_x_m = 0.0;
  double min_y_m = 0.0;
  double max_y_m = 0.0;
  double width_m = 1.0;      // along x, at the top of the walls
  double depth_m = 0.5;      // below the sand
  double wall_run_m = 0.05;  // horizontal run of each wall

  // Depth (metres) below the sand at (x, y): depth_m on the floor, 0 outside.
  double DepthAt(double x_m, double y_m) const;
};

// A wooden wedge rising along +x at `slope_rad` from its foot to a flat top
// `height_m` above `base_z_m`, ending in a vertical drop to the sand.
struct Ramp {
  double start_x_m = 0.0;  // foot of the incline
  double min_y_m = 0.0;
  double max_y_m = 0.0;
  double slope_rad = 0.5235987755982988;  // 30 degrees
  double height_m = 1.0;
  double top_length_m = 2.0;
  double base_z_m = 0.0;  // world height of the foot (the sand there)

  double top_start_x_m() const;
  double end_x_m() const { return top_start_x_m() + top_length_m; }
  // World height (metres) of the ramp surface at (x, y), or nullopt off it.
  std::optional<double> SurfaceAt(double x_m, double y_m) const;
};

struct ObstacleCourseLayout {
  Eigen::Vector2d min_m = Eigen::Vector2d(-5.0, -15.0);
  Eigen::Vector2d max_m = Eigen::Vector2d(45.0, 15.0);
  double resolution_m = 0.02;
  std::vector<PlaneWave> sand_waves;  // rolling sand about z = 0
  std::vector<Boulder> boulders;
  Ditch ditch;
  Ramp ramp;

  // Height (metres) of the sand alone at (x, y).
  double SandHeightAt(double x_m, double y_m) const { return EvaluateWaves(sand_waves, x_m, y_m); }
};

// The course for `seed`. The sand and the ten 0.5 m boulders depend on the
// seed; the ditch, the ramp and the larger boulders sit at fixed places along
// the default walk (y = 0, heading +x), seen 1-9 m ahead as it passes:
//   boulders 1 m tall at x = 5 (left), 30 (right), 35 (left); the 1.5 m
//   boulder, 4 m long and 2 m wide, at x = 12 (left); a 0.5 m one at
//   x = 7.5 (right); the ditch across the walk at x = 17; the 30 degree ramp
//   at x = 22-26 on the right (y in [-4.5, -1.6]).
ObstacleCourseLayout MakeObstacleCourseLayout(uint64_t seed);

// Samples the layout on its grid: sand, minus the ditch, then the maximum of
// that, the ramp and the boulders.
HeightField RenderObstacleCourse(const ObstacleCourseLayout& layout);

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_OBSTACLE_COURSE_H_
