# Scanner-to-body calibration from the legs (paper, section 3): the foot
# detector (OpenCV) and the procedure over any leg and scanner (core types
# only). The program, which drives the simulator's robot, is
# sensor_bridge/bridge's locus-calibrate (client/ may not include the
# simulator).
add_library(locus_leg_calibration STATIC foot_detection.cc leg_calibration.cc)
target_link_libraries(locus_leg_calibration PUBLIC locus_core opencv_core opencv_imgproc
                                                   Eigen3::Eigen absl::status absl::statusor
                                                   PRIVATE absl::strings)
