add_library(granshock_continuum closure.cpp solver.cpp implicit.cpp ten_moment.cpp)
target_link_libraries(granshock_continuum PUBLIC granshock_core)
# OpenMP over rows for the second core (results do not depend on the number of threads).
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(granshock_continuum PRIVATE OpenMP::OpenMP_CXX)
endif()
# The implicit steady-state path: PETSc (Debian: petsc-dev, 3.18) over Open MPI.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(MPI REQUIRED COMPONENTS C)
target_link_libraries(granshock_continuum PRIVATE PkgConfig::PETSC MPI::MPI_C)
