add_library(granshock_fields accumulator.cpp shock.cpp analysis.cpp merge.cpp knudsen.cpp)
target_link_libraries(granshock_fields PUBLIC granshock_core granshock_grains)
