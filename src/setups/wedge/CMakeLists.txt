# SPDX-License-Identifier: MIT
# The paper's experiment (src/modules.toml: setups/wedge): geometry, inflow, sampling, the steady
# rule and the wall meter, parsed once for every method.
add_library(granshock_setup_wedge experiment.cpp wedge.cpp wall_flux.cpp)
target_link_libraries(granshock_setup_wedge PUBLIC granshock_core granshock_grains granshock_md granshock_fields)
