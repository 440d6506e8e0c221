# Tests of the bridge's library (locus_bridge_lib): its sources and formats.
locus_add_test(bridge_sources_unit_test
  SOURCES frame_log_test.cc png_dataset_test.cc
  LIBS locus_bridge_lib opencv_imgcodecs)
