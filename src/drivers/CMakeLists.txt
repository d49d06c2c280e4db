# SPDX-License-Identifier: MIT
# The run drivers (src/modules.toml: drivers): md on the wedge, dsmc, continuum, render, replicas
# and sweeps, each writing its run directory.
add_library(granshock_drivers run_kind.cpp md_wedge.cpp continuum_config.cpp continuum_run.cpp ten_moment_run.cpp dsmc_run.cpp
                              render_run.cpp ensemble.cpp)
target_link_libraries(granshock_drivers
  PUBLIC granshock_core granshock_grains granshock_md granshock_dsmc granshock_fields granshock_continuum
         granshock_track granshock_parallel granshock_setup_wedge granshock_analysis)
