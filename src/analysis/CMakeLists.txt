# SPDX-License-Identifier: MIT
# The wedge flow's analysis (src/modules.toml: analysis): regions, shocks and fans, the free
# stream, comparisons; on any fields.h5.
add_library(granshock_analysis wedge_analysis.cpp)
target_link_libraries(granshock_analysis PUBLIC granshock_core granshock_md granshock_fields)
