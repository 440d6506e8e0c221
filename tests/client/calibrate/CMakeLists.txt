# Scanner-to-body calibration (client/calibrate) on the simulator's robot.
locus_add_test(client_calibrate_foot_detection_test SOURCES foot_detection_test.cc
  LIBS locus_leg_calibration locus_sim)
locus_add_test(client_calibrate_leg_calibration_test SOURCES leg_calibration_test.cc
  LIBS locus_leg_calibration locus_sim)
