# The Perception Imaging Manager: the simulator (core only, linked by tests
# too) and the bridge program that streams frames to the server.
add_subdirectory(sim)
if(NOT LOCUS_CORE_ONLY)
  add_subdirectory(device)
  add_subdirectory(bridge)
endif()
