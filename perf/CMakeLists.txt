add_library(dem_tiled_state STATIC tiled_state.cpp)
target_link_libraries(dem_tiled_state PUBLIC dem_checkpoint)

# The whole step's rate without Google Benchmark (the offline GPU check).
add_executable(dem_step_rate step_rate.cpp)
set_target_properties(dem_step_rate PROPERTIES OUTPUT_NAME dem-step-rate)
target_link_libraries(dem_step_rate PRIVATE dem_tiled_state)

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "dem2d: no Google Benchmark: dem-bench is not built")
  return()
endif()
add_executable(dem_bench bench_kernels.cpp)
set_target_properties(dem_bench PROPERTIES OUTPUT_NAME dem-bench)
target_link_libraries(dem_bench PRIVATE dem_tiled_state benchmark::benchmark)
