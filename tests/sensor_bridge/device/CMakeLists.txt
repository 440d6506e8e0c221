# Tests of the scanner driver library (locus_device): the raw format and the
# TCP driver on a loopback socket.
locus_add_test(device_scanner_driver_test
  SOURCES raw_scan_format_test.cc tcp_scanner_driver_test.cc
  LIBS locus_device Threads::Threads)
