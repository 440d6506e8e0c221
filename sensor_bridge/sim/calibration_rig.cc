#include "sensor_bridge/sim/calibration_rig.h"

#include "sensor_bridge/sim/terrains.h"

namespace locus::sim {

CalibrationRig::CalibrationRig(const CalibrationRigOptions& options)
    : options_(options),
      ground_(std::make_unique<HeightField>(MakePlane(0.0, {-10.0, -10.0}, {15.0, 10.0}, 0.5))) {
  ScannerSimOptions scanner;
  scanner.scanner.rows = options.image_side_px;
  scanner.scanner.cols = options.image_side_px;
  scanner.range_noise_sigma_m = options.range_noise_sigma_m;
  scanner.artefacts.legs.enabled = true;
  scanner.artefacts.legs.foot_marker_radius_m = options.foot_marker_radius_m;
  scanner.artefacts.legs.geometry.radius_m = options.leg_radius_m;
  scanner_ = std::make_unique<ScannerSimulator>(*ground_, scanner, options.seed);
}

core::RangeFrame CalibrationRig::FrameWithFootAt(const Eigen::Vector3d& foot_in_body_m,
                                                 uint64_t frame_id) const {
  core::RobotState robot;
  robot.body_in_world = core::PoseFromTranslationRpy(
      Eigen::Vector3d(0.0, 0.0, options_.body_height_m), 0.0, 0.0, 0.0);
  const core::LegGeometry& legs = scanner_->options().artefacts.legs.geometry;
  robot.legs.resize(legs.hip_in_body_m.size());
  for (std::size_t i = 0; i < robot.legs.size(); ++i) {
    const Eigen::Vector3d& hip = legs.hip_in_body_m[i];
    // Standing 0.8 m behind its hip: out of the scanner's view.
    robot.legs[i].foot_in_body_m = Eigen::Vector3d(hip.x() - 0.8, hip.y(), -options_.body_height_m);
    robot.legs[i].in_contact = true;
  }
  robot.legs[options_.leg].foot_in_body_m = foot_in_body_m;
  robot.legs[options_.leg].in_contact = false;
  return scanner_->Acquire(robot, options_.true_sensor_in_body, "calibration", frame_id,
                           static_cast<int64_t>(frame_id) * 1'000'000'000);
}

}  // namespace locus::sim
