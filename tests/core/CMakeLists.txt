locus_add_test(core_scanner_model_test SOURCES scanner_model_round_trip_test.cc LIBS locus_core)
locus_add_test(core_polygon_test SOURCES polygon_rasterizer_test.cc LIBS locus_core)
locus_add_test(core_locus_solver_plane_test SOURCES locus_solver_plane_accuracy_test.cc LIBS locus_core)
locus_add_test(core_locus_solver_obstacle_course_test
  SOURCES locus_solver_obstacle_course_test.cc LIBS locus_core locus_sim)
locus_add_test(core_locus_solver_fusion_test
  SOURCES locus_solver_fusion_test.cc LIBS locus_core locus_sim)
locus_add_test(core_locus_solver_occlusion_test
  SOURCES locus_solver_occlusion_test.cc LIBS locus_core locus_sim)
locus_add_test(core_locus_solver_image_border_test
  SOURCES locus_solver_image_border_test.cc LIBS locus_core)
locus_add_test(core_locus_solver_settle_views_test
  SOURCES locus_solver_settle_views_test.cc LIBS locus_core locus_sim)
locus_add_test(core_locus_map_accumulator_test
  SOURCES locus_map_accumulator_test.cc LIBS locus_core locus_sim)
locus_add_test(core_locus_solver_threads_test
  SOURCES locus_solver_threads_test.cc LIBS locus_core locus_sim)
locus_add_test(core_locus_solver_cancellation_test
  SOURCES locus_solver_cancellation_test.cc LIBS locus_core locus_sim)
locus_add_test(core_range_pyramid_test SOURCES range_pyramid_test.cc LIBS locus_core)
locus_add_test(core_plane_pool_test SOURCES plane_pool_test.cc LIBS locus_core)
locus_add_test(core_subimage_rect_test
  SOURCES subimage_rect_test.cc LIBS locus_core locus_sim)
locus_add_test(core_ground_footprint_test
  SOURCES ground_footprint_test.cc LIBS locus_core locus_sim)
add_subdirectory(preprocessing)
# Compiles core/subimage.cc itself under UBSan (float-cast-overflow is not
# part of GCC's -fsanitize=undefined), so an int overflow aborts the test.
locus_add_test(core_subimage_rect_overflow_test
  SOURCES subimage_rect_overflow_test.cc ${PROJECT_SOURCE_DIR}/core/subimage.cc LIBS locus_core)
target_compile_options(core_subimage_rect_overflow_test PRIVATE
  -fsanitize=undefined,float-cast-overflow -fno-sanitize-recover=all)
target_link_options(core_subimage_rect_overflow_test PRIVATE
  -fsanitize=undefined,float-cast-overflow)
# line_search.cc built into the test with UBSan's float-cast-overflow check,
# fatal, as the subimage overflow test builds subimage.cc.
locus_add_test(core_locus_solver_thin_band_test
  SOURCES locus_solver_thin_band_test.cc ${PROJECT_SOURCE_DIR}/core/locus_solver/line_search.cc
  LIBS locus_core)
target_compile_options(core_locus_solver_thin_band_test PRIVATE
  -fsanitize=undefined,float-cast-overflow -fno-sanitize-recover=all)
target_link_options(core_locus_solver_thin_band_test PRIVATE
  -fsanitize=undefined,float-cast-overflow)
locus_add_test(core_locus_solver_finite_cells_test
  SOURCES locus_solver_finite_cells_test.cc LIBS locus_core locus_sim)
locus_add_test(core_elevation_compensation_test
  SOURCES elevation_compensation_test.cc LIBS locus_core)
locus_add_test(core_calibration_fit_test SOURCES calibration_fit_test.cc LIBS locus_core)
locus_add_test(core_open_cells_test SOURCES open_cells_test.cc LIBS locus_core locus_sim)
