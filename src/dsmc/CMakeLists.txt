# SPDX-License-Identifier: MIT
add_library(granshock_dsmc dsmc.cpp)
target_link_libraries(granshock_dsmc PUBLIC granshock_md granshock_grains granshock_core)
# OpenMP over chunks of particles (flight) and of cells (collisions); the result does not depend
# on the number of threads (a random stream per chunk of cells, sums in chunk order).
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(granshock_dsmc PRIVATE OpenMP::OpenMP_CXX)
endif()
