# One test binary per preprocessing stage (core/preprocessing/).
foreach(stage IN ITEMS known_region_defects low_reflectance mixed_pixels ambiguity_interval leg_mask
        range_edges)
  locus_add_test(core_preprocessing_${stage}_test SOURCES ${stage}_test.cc LIBS locus_core)
endforeach()
