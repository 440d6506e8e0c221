# The foothold planner: the search over a map (no network: core types only),
# the step planner on the client library, and locus-planner.
add_library(locus_foothold_planner STATIC foot_disc.cc foothold_planner.cc leg_layout.cc)
target_link_libraries(locus_foothold_planner PUBLIC locus_core Eigen3::Eigen absl::status
                                                    absl::statusor absl::strings)

add_library(locus_step_planner STATIC step_planner.cc step_plan_output.cc)
# (locus_console: the plan's PNG is drawn over the console's map picture.)
target_link_libraries(locus_step_planner PUBLIC locus_foothold_planner locus_client locus_console
                                         PRIVATE absl::str_format)

add_executable(locus-planner main_planner.cc)
target_link_libraries(locus-planner PRIVATE locus_step_planner locus_program_flags absl::flags
                                            absl::flags_parse
                                            absl::flags_usage)
