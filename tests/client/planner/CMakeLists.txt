# The foothold planner (client/planner) on generated terrain; its walk over
# the simulated obstacle course with a real server is in tests/integration.
locus_add_test(client_planner_foothold_planner_test SOURCES foothold_planner_test.cc
  LIBS locus_foothold_planner)
locus_add_test(client_planner_leg_layout_test SOURCES leg_layout_test.cc
  LIBS locus_foothold_planner)
locus_add_test(client_planner_step_planner_test SOURCES step_planner_test.cc
  LIBS locus_step_planner)
# The truth a foothold on the simulated obstacle course is checked against.
add_library(locus_foothold_truth STATIC foothold_truth.cc)
target_link_libraries(locus_foothold_truth PUBLIC locus_sim Eigen3::Eigen)
locus_add_test(client_planner_foothold_truth_test SOURCES foothold_truth_test.cc
  LIBS locus_foothold_truth)
