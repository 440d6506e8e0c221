# The science: geometry, the scanner model, frames, preprocessing, the Locus
# method. Eigen, OpenCV (core, imgproc) and Abseil only.
add_library(locus_core STATIC
  calibration_fit.cc
  elevation_compensation.cc
  elevation_correction.cc
  elevation_map.cc
  field_error.cc
  grid_geometry.cc
  ground_footprint.cc
  locus_solver.cc
  locus_solver/frame_view.cc
  locus_solver/line_bounds.cc
  locus_solver/line_search.cc
  locus_solver/tile_solver.cc
  open_cells.cc
  polygon.cc
  plane_pool.cc
  pose.cc
  preprocessed_frame.cc
  preprocessing/ambiguity_interval.cc
  preprocessing/known_region_defects.cc
  preprocessing/leg_mask.cc
  preprocessing/low_reflectance.cc
  preprocessing/mixed_pixels.cc
  preprocessing/range_edges.cc
  range_frame.cc
  range_pyramid.cc
  scanner_model.cc
  subimage.cc)
target_include_directories(locus_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
# The solver's files without errno from math: std::sqrt is then one
# instruction rather than one plus a test (and a libm call) for a negative
# argument, on each of the millions a map takes; nothing reads errno and the
# results are the same bit for bit (tests/bench/locus_map_digest).
set_source_files_properties(
  locus_solver.cc locus_solver/frame_view.cc locus_solver/line_bounds.cc
  locus_solver/line_search.cc locus_solver/tile_solver.cc
  PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_link_libraries(locus_core PUBLIC
  Eigen3::Eigen opencv_core opencv_imgproc
  absl::status absl::statusor absl::strings absl::cord absl::span)

# The baseline the Locus method is measured against (core/baseline/).
add_subdirectory(baseline)
