# SPDX-License-Identifier: MIT
add_library(granshock_dsmc dsmc.cpp)
target_link_libraries(granshock_dsmc PUBLIC granshock_md granshock_core)
