add_library(dem_kernels STATIC
  particles.cpp cell.cpp binning.cpp neighbor.cpp force.cpp integrator.cpp
  diagnostics.cpp simulation.cpp stability.cpp kernel_timer.cpp)
target_include_directories(dem_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem_kernels PUBLIC Kokkos::kokkos)
if(DEM_REAL STREQUAL "float")
  target_compile_definitions(dem_kernels PUBLIC DEM_USE_FLOAT)
elseif(DEM_REAL STREQUAL "mixed")
  target_compile_definitions(dem_kernels PUBLIC DEM_MIXED)
endif()
target_compile_options(dem_kernels PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra>)
