# Tests of the bridge's library (locus_bridge_lib): its sources and formats.
locus_add_test(bridge_sources_unit_test
  SOURCES device_frame_source_test.cc frame_log_test.cc png_dataset_test.cc
  LIBS locus_bridge_lib opencv_imgcodecs Threads::Threads)
