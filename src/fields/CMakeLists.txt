add_library(granshock_fields accumulator.cpp shock.cpp analysis.cpp merge.cpp)
target_link_libraries(granshock_fields PUBLIC granshock_core)
