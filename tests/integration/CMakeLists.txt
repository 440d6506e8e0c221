locus_add_test(integration_end_to_end_test
  SOURCES end_to_end_test.cc child_process.cc
  LIBS locus_client locus_sim locus_core opencv_imgcodecs absl::time absl::strings)
target_compile_definitions(integration_end_to_end_test PRIVATE
  LOCUS_SERVER_PATH="$<TARGET_FILE:locus-server>"
  LOCUS_BRIDGE_PATH="$<TARGET_FILE:locus-bridge>"
  LOCUS_CONSOLE_PATH="$<TARGET_FILE:locus-console>")
add_dependencies(integration_end_to_end_test locus-server locus-bridge locus-console)
