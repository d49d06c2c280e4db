add_library(granshock_md contact_law.cpp effective_restitution.cpp prism.cpp engine.cpp config.cpp init.cpp run.cpp state_io.cpp trajectory.cpp)
target_link_libraries(granshock_md PUBLIC granshock_core)
