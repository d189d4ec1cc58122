find_package(benchmark REQUIRED)
add_executable(dem_bench bench_kernels.cpp tiled_state.cpp)
set_target_properties(dem_bench PROPERTIES OUTPUT_NAME dem-bench)
target_link_libraries(dem_bench PRIVATE dem_checkpoint benchmark::benchmark)
