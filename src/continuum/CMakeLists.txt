add_library(granshock_continuum closure.cpp solver.cpp)
target_link_libraries(granshock_continuum PUBLIC granshock_core)
# OpenMP over rows for the second core (results do not depend on the number of threads).
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(granshock_continuum PRIVATE OpenMP::OpenMP_CXX)
endif()
