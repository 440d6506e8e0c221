# locus_baseline: elevation_mapping's per-cell Kalman height filter
# (Fankhauser et al. 2014), the method the Locus maps are measured against.
# Core dependencies only; not linked by the server.
add_library(locus_baseline STATIC height_map_fusion.cc)
target_include_directories(locus_baseline PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locus_baseline PUBLIC locus_core absl::status absl::statusor absl::span)
