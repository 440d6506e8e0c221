# locus_sim: synthetic terrain, a ray-casting model of the range scanner and a
# simulated walk (the paper's "synthetic images"). Core only: no gRPC, no
# protobuf, so LOCUS_CORE_ONLY builds and tests it.
add_library(locus_sim STATIC
  calibration_rig.cc
  height_field.cc
  internal/random.cc
  obstacle_course.cc
  plane_waves.cc
  scanner_simulator.cc
  slope_breaks.cc
  terrains.cc
  walk.cc
  drift_walk.cc)
target_include_directories(locus_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locus_sim PUBLIC
  locus_core Eigen3::Eigen absl::status absl::statusor absl::strings)

# Ground-truth visibility (which cells a frame truly sees): part of locus_sim.
target_sources(locus_sim PRIVATE visibility.cc)

# Real elevation models as terrain (GeoTIFF through GDAL, NumPy .npy) and
# the dem: scenario: a separate library so locus_sim stays on core; GDAL
# (Debian libgdal-dev, installed by deploy/install_deps.sh) is no transport
# or storage, so LOCUS_CORE_ONLY builds it too.
locus_find_package(GDAL CONFIG)
add_library(locus_sim_dem STATIC dem_scenario.cc dem_terrain.cc npy_grid.cc)
target_include_directories(locus_sim_dem PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locus_sim_dem PUBLIC
  locus_sim GDAL::GDAL absl::status absl::statusor absl::strings)
