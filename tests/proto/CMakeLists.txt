# Wire <-> core conversions.
locus_add_test(proto_frame_conversion_test
  SOURCES frame_conversion_test.cc
  LIBS locus_proto)
locus_add_test(proto_map_request_conversion_test
  SOURCES map_request_conversion_test.cc
  LIBS locus_proto)
locus_add_test(proto_elevation_map_conversion_test
  SOURCES elevation_map_conversion_test.cc
  LIBS locus_proto)
locus_add_test(proto_subimage_conversion_test
  SOURCES subimage_conversion_test.cc
  LIBS locus_proto)
locus_add_test(proto_field_limits_test
  SOURCES field_limits_test.cc
  LIBS locus_proto)
