# The Local Terrain Mapper measured against the simulator's ground truth
# (issue 4): an evaluation library, the locus_ltm_eval program that prints
# the table, and tests asserting the issue's targets. Core + simulator only,
# so it builds with LOCUS_CORE_ONLY.
add_library(locus_ltm_evaluation STATIC ltm_evaluation.cc)
target_include_directories(locus_ltm_evaluation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locus_ltm_evaluation PUBLIC
  locus_core locus_baseline locus_sim locus_sim_dem Threads::Threads
  absl::status absl::statusor absl::strings absl::str_format)

add_executable(locus_ltm_eval ltm_eval_main.cc)
target_link_libraries(locus_ltm_eval PRIVATE locus_ltm_evaluation absl::strings)
