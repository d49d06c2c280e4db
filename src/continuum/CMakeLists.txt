add_library(granshock_continuum solver.cpp ten_moment.cpp implicit_loader.cpp)
target_link_libraries(granshock_continuum PUBLIC granshock_core granshock_grains PRIVATE ${CMAKE_DL_LIBS})
# where the loader looks last for the PETSc plugin (implicit_plugin.hpp lists the others)
target_compile_definitions(granshock_continuum PRIVATE
  GRANSHOCK_PLUGIN_BUILD_DIR="${CMAKE_BINARY_DIR}")
# OpenMP over rows for the second core (results do not depend on the number of threads).
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(granshock_continuum PRIVATE OpenMP::OpenMP_CXX)
endif()

# The implicit steady-state path on PETSc (Debian: petsc-dev, 3.18) over Open MPI, built alone
# into a module the loader opens on the first implicit solve, so that no other path maps PETSc's
# solver stack (implicit_plugin.hpp). It carries its own copy of the continuum and core code it
# calls; everything but its one entry point is hidden.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(MPI REQUIRED COMPONENTS C)
add_library(granshock_implicit MODULE implicit.cpp)
target_link_libraries(granshock_implicit PRIVATE granshock_continuum PkgConfig::PETSC MPI::MPI_C)
target_link_options(granshock_implicit PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(granshock_implicit PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} PREFIX "lib" OUTPUT_NAME granshock_implicit
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# PREFIX/lib/granshock: found from PREFIX/bin and PREFIX/lib/python3/dist-packages/granshock
install(TARGETS granshock_implicit LIBRARY DESTINATION lib/granshock)
