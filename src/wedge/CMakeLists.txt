add_library(granshock_wedge wedge.cpp wall_flux.cpp continuum_config.cpp continuum_run.cpp dsmc_run.cpp analysis.cpp paper.cpp paper_claims.cpp paper_table.cpp report.cpp render_run.cpp ensemble.cpp)
target_link_libraries(granshock_wedge PUBLIC granshock_md granshock_dsmc granshock_fields granshock_continuum granshock_track granshock_parallel)
target_compile_definitions(granshock_wedge PRIVATE GRANSHOCK_PYTHON_DIR="${CMAKE_SOURCE_DIR}/python"
                                                   GRANSHOCK_CONFIG_DIR="${CMAKE_SOURCE_DIR}/configs")
