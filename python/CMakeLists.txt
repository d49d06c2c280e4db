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
