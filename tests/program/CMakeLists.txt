# program/: the command line and the log every program shares.
locus_add_test(program_command_line_test SOURCES command_line_test.cc
  LIBS locus_program absl::flags)
locus_add_test(program_logging_test SOURCES logging_test.cc LIBS locus_program)
locus_add_test(program_log_rate_limit_test SOURCES log_rate_limit_test.cc LIBS locus_program)
