#ifndef LOCUS_SENSOR_BRIDGE_SIM_VISIBILITY_H_
#define LOCUS_SENSOR_BRIDGE_SIM_VISIBILITY_H_

#include "Eigen/Core"
#include "core/pose.h"
#include "core/scanner_model.h"
#include "sensor_bridge/sim/height_field.h"

namespace locus::sim {

// Ground-truth visibility: whether the scanner of a frame sees the true
// surface point above a world (x, y), so an evaluation knows which map
// cells each frame truly sees and which are truly occluded.
struct VisibilityOptions {
  // The target is lifted this far (metres, world z) above the surface, and
  // the ray must reach to within this distance (metres, along the ray) of
  // it, so that the ray-marching error of HeightField::IntersectRay and the
  // non-planar bilinear surface at grazing incidence do not hide a point
  // that the scanner sees.
  double tolerance_m = 0.01;
};

// What one frame's scanner makes of the true surface point at (x, y).
enum class PointVisibility {
  kOutOfView,  // behind the sensor, outside the image, or beyond max range
  kOccluded,   // inside the image, but terrain stops the ray before it
  kVisible,    // inside the image and the ray reaches it unobstructed
};

// The visibility oracle of one scanner over one terrain. Non-owning: the
// terrain must outlive it.
class VisibilityOracle {
 public:
  // `max_range_m`: no return beyond this range (ScannerSimulator::
  // effective_max_range_m()). `scanner` must be valid.
  VisibilityOracle(const HeightField& terrain, const core::ScannerModel& scanner,
                   double max_range_m, VisibilityOptions options = {});
  VisibilityOracle(HeightField&& terrain, const core::ScannerModel& scanner, double max_range_m,
                   VisibilityOptions options = {}) = delete;

  // Visibility of the true surface point (x, y, HeightAt(x, y)) (world
  // frame, metres) from a sensor at `sensor_in_world`. A point outside the
  // terrain's extent is kOutOfView (the simulated scanner returns nothing
  // there).
  PointVisibility Classify(const core::Pose3& sensor_in_world, double x_m, double y_m) const;

  // As Classify(), given world_in_sensor = sensor_in_world.inverse() too
  // (saves the inversion in loops over cells).
  PointVisibility Classify(const core::Pose3& sensor_in_world, const core::Pose3& world_in_sensor,
                           double x_m, double y_m) const;

  bool IsVisible(const core::Pose3& sensor_in_world, double x_m, double y_m) const {
    return Classify(sensor_in_world, x_m, y_m) == PointVisibility::kVisible;
  }

  const HeightField& terrain() const { return *terrain_; }
  const core::ScannerModel& scanner() const { return scanner_; }

 private:
  const HeightField* terrain_;
  core::ScannerModel scanner_;
  double max_range_m_;
  VisibilityOptions options_;
};

}  // namespace locus::sim

#endif  // LOCUS_SENSOR_BRIDGE_SIM_VISIBILITY_H_
