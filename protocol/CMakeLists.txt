# The protocol: sample generation and the stage functions on a dem::Simulation (no file
# I/O; rows, snapshots and checkpoints go to a sink that the caller provides).
add_library(dem_sample STATIC sample.cpp)
target_include_directories(dem_sample PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(dem_sample PUBLIC cxx_std_17)

# The run's state beside the simulation (header-only): checkpoints and snapshots use it.
add_library(dem_run_state INTERFACE)
target_include_directories(dem_run_state INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

# The stage functions need fmt (messages, state labels); an offline GPU machine without
# it builds the kernels and their tests only.
find_package(fmt QUIET)
if(NOT fmt_FOUND)
  return()
endif()
add_library(dem_protocol STATIC stages.cpp measures.cpp)
target_include_directories(dem_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem_protocol PUBLIC dem_kernels dem_sample fmt::fmt)
target_compile_options(dem_protocol PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra>)
