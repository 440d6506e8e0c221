# Tests of the simulator (locus_sim): one binary per behaviour pinned.
set(LOCUS_SIM_TESTS
  default_mount_footprint_test
  frame_determinism_test
  frame_validity_test
  height_field_interpolation_test
  no_return_pixels_test
  obstacle_course_features_test
  obstacle_course_visibility_test
  range_noise_statistics_test
  ray_intersection_test
  raycast_analytic_range_test
  rolling_field_test
  slope_breaks_test
  scenario_parsing_test
  walk_steps_test
  drift_errors_test)
foreach(test_name IN LISTS LOCUS_SIM_TESTS)
  locus_add_test(sim_${test_name} SOURCES ${test_name}.cc LIBS locus_sim)
endforeach()
# The preprocessing stages against the simulator's artefacts (locus_sim + core).
locus_add_test(sim_artefact_detection_test SOURCES artefact_detection_test.cc LIBS locus_sim locus_core)
# The bridge program's library (gRPC, protobuf): not in LOCUS_CORE_ONLY builds.
if(NOT LOCUS_CORE_ONLY)
  add_subdirectory(device)
  add_subdirectory(bridge)
endif()
# Elevation models for the dem: scenario (locus_sim_dem; GDAL writes the
# test rasters).
locus_add_test(sim_dem_scenario_test SOURCES dem_scenario_test.cc LIBS locus_sim_dem)
