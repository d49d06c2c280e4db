add_library(granshock_md prism.cpp engine.cpp config.cpp init.cpp run.cpp state_io.cpp trajectory.cpp)
target_link_libraries(granshock_md PUBLIC granshock_core granshock_grains)
