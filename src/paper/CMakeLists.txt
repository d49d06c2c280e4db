# SPDX-License-Identifier: MIT
# `granshock paper` (src/modules.toml: paper): the stages, the claims, the figures and the report.
add_library(granshock_paper paper.cpp regime_map.cpp paper_claims.cpp paper_table.cpp report.cpp)
target_link_libraries(granshock_paper
  PUBLIC granshock_core granshock_md granshock_fields granshock_setup_wedge granshock_analysis
         granshock_drivers)
target_compile_definitions(granshock_paper PRIVATE GRANSHOCK_PYTHON_DIR="${CMAKE_SOURCE_DIR}/python"
                                                   GRANSHOCK_CONFIG_DIR="${CMAKE_SOURCE_DIR}/configs")
