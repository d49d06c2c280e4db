add_library(granshock_core
  config.cpp h5.cpp io.cpp progress.cpp resources.cpp run_dir.cpp)
target_include_directories(granshock_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
target_include_directories(granshock_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(granshock_core PUBLIC fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES} ${HDF5_C_HL_LIBRARIES})
target_compile_definitions(granshock_core PUBLIC ${HDF5_DEFINITIONS})
