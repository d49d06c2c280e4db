add_executable(granshock main.cpp md_command.cpp analysis_commands.cpp track_commands.cpp)
target_link_libraries(granshock PRIVATE granshock_md granshock_paper CLI11::CLI11)
set_target_properties(granshock PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

install(TARGETS granshock RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# the PETSc plugin the first implicit continuum solve opens (src/continuum/implicit_plugin.hpp)
add_dependencies(granshock granshock_implicit)
