# The Local Terrain Mapper measured against the simulator's ground truth
# (issue 4): an evaluation library, the locus_ltm_eval program that prints
# the table, and tests asserting the issue's targets. Core + simulator only,
# so it builds with LOCUS_CORE_ONLY.
add_library(locus_ltm_evaluation STATIC eval_scenarios.cc ltm_evaluation.cc surface_continuity.cc)
target_include_directories(locus_ltm_evaluation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locus_ltm_evaluation PUBLIC
  locus_core locus_baseline locus_sim locus_sim_dem Threads::Threads
  absl::status absl::statusor absl::strings absl::str_format)

add_executable(locus_ltm_eval ltm_eval_main.cc)
target_link_libraries(locus_ltm_eval PRIVATE locus_ltm_evaluation locus_program absl::flags absl::strings)

# Real DEMs are read from ../shared/data (never copied into the repository);
# the tests that need them exist only when that folder does.
set(LOCUS_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")
cmake_path(NORMAL_PATH LOCUS_SHARED_DATA_DIR)

locus_add_test(eval_visibility_test SOURCES visibility_test.cc LIBS locus_sim)
locus_add_test(eval_dem_terrain_test SOURCES dem_terrain_test.cc LIBS locus_sim_dem opencv_imgcodecs)
locus_add_test(eval_height_map_fusion_test SOURCES height_map_fusion_test.cc
  LIBS locus_baseline locus_sim)
# The issue-4 targets, at the issue's thresholds.
add_executable(eval_ltm_targets_test ltm_accuracy_targets_test.cc)
target_link_libraries(eval_ltm_targets_test PRIVATE locus_test_support locus_ltm_evaluation)
gtest_discover_tests(eval_ltm_targets_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# Issue 12: honest stddevs under both policies on the generated terrains.
add_executable(eval_ltm_calibration_test ltm_calibration_test.cc)
target_link_libraries(eval_ltm_calibration_test PRIVATE locus_test_support locus_ltm_evaluation)
gtest_discover_tests(eval_ltm_calibration_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# Issue 12: seen ground at breaks of slope stays KNOWN.
add_executable(eval_ltm_slope_breaks_test ltm_slope_breaks_test.cc)
target_link_libraries(eval_ltm_slope_breaks_test PRIVATE locus_test_support locus_ltm_evaluation)
gtest_discover_tests(eval_ltm_slope_breaks_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
if(EXISTS "${LOCUS_SHARED_DATA_DIR}/dem/swiss_hinwil_2m.tif")
  locus_add_test(eval_dem_terrain_hinwil_test SOURCES dem_terrain_hinwil_test.cc LIBS locus_sim_dem)
  target_compile_definitions(eval_dem_terrain_hinwil_test PRIVATE
    LOCUS_SHARED_DATA_DIR="${LOCUS_SHARED_DATA_DIR}")
  target_compile_definitions(eval_ltm_targets_test PRIVATE
    LOCUS_SHARED_DATA_DIR="${LOCUS_SHARED_DATA_DIR}")
  target_compile_definitions(eval_ltm_slope_breaks_test PRIVATE
    LOCUS_SHARED_DATA_DIR="${LOCUS_SHARED_DATA_DIR}")
  target_compile_definitions(eval_ltm_calibration_test PRIVATE
    LOCUS_SHARED_DATA_DIR="${LOCUS_SHARED_DATA_DIR}")
endif()
