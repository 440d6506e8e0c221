#ifndef LOCUS_TESTS_SERVER_MOUNT_CALIBRATION_H_
#define LOCUS_TESTS_SERVER_MOUNT_CALIBRATION_H_

// A calibration for the registry tests: the scanner mounted z_m above the
// body origin, fitted to 1 cm at time 7.

#include "core/calibration_fit.h"

namespace locus::testing {

inline core::SensorCalibration MountUp(double z_m) {
  core::SensorCalibration calibration;
  calibration.sensor_in_body.translation().z() = z_m;
  calibration.accuracy_m = 0.01;
  calibration.fitted_ns = 7;
  return calibration;
}

}  // namespace locus::testing

#endif  // LOCUS_TESTS_SERVER_MOUNT_CALIBRATION_H_
