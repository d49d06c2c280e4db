find_package(benchmark REQUIRED)
add_executable(md_throughput md_throughput.cpp)
target_link_libraries(md_throughput PRIVATE granshock_md benchmark::benchmark)
