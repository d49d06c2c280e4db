# SPDX-License-Identifier: MIT
# The compiled core of the Python package `granshock` (python/granshock/__init__.py loads it from
# the build tree: BUILD/python/granshock/_granshock*.so).
pybind11_add_module(_granshock MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(_granshock PRIVATE granshock_paper)
add_dependencies(_granshock granshock_implicit)  # opened on the first implicit solve
set_target_properties(_granshock PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/granshock)
# `cmake --install`: the package (the compiled core beside its Python files) where Debian's
# /usr/bin/python3 looks for PREFIX/lib/python3/dist-packages (PREFIX /usr/local or /usr)
install(TARGETS _granshock LIBRARY DESTINATION lib/python3/dist-packages/granshock)
install(DIRECTORY granshock/ DESTINATION lib/python3/dist-packages/granshock FILES_MATCHING PATTERN "*.py")
# ... and for a PREFIX whose lib/python3/dist-packages that interpreter does not search (Debian's
# /usr/local: it reads /usr/local/lib/python3.N/dist-packages), a granshock.pth in the site
# directory it does search under PREFIX (scripts/python_site_pth.py asks the interpreter)
install(CODE "execute_process(COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/python_site_pth.py
  \${CMAKE_INSTALL_PREFIX} \${CMAKE_INSTALL_PREFIX}/lib/python3/dist-packages COMMAND_ERROR_IS_FATAL ANY)")
