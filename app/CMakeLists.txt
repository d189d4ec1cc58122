# Checkpoints need only the kernels (no toml++, no fmt), so the benchmarks link them in
# every build, CUDA included.
add_library(dem_checkpoint STATIC checkpoint_format.cpp checkpoint.cpp files.cpp)
target_include_directories(dem_checkpoint PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dem_checkpoint PUBLIC dem_kernels dem_run_state)
# The state snapshot format, its reader and its meta.toml (no Kokkos): the app and the
# analysis both read states through it, so it is built with or without the app. The
# particle-size table (format/size_table) is a CSV read beside it, equally Kokkos-free.
# An offline GPU machine may lack toml++, CLI11 and fmt: it then builds the kernels,
# checkpoints and the GPU check's programs (perf/gpu/run.sh) without the app.
find_package(tomlplusplus QUIET)
if(NOT tomlplusplus_FOUND)
  message(STATUS "dem2d: no toml++: state files, the app and the analysis are not built")
  return()
endif()
add_library(dem_state_files STATIC format/state_files.cpp format/size_table.cpp)
dem_host_only(format/state_files.cpp format/size_table.cpp)
target_include_directories(dem_state_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/format)
target_link_libraries(dem_state_files PRIVATE tomlplusplus::tomlplusplus)
target_compile_features(dem_state_files PUBLIC cxx_std_17)
if(NOT DEM_BUILD_APP)
  return()
endif()

find_package(CLI11 QUIET)
find_package(fmt QUIET)
if(NOT CLI11_FOUND OR NOT fmt_FOUND OR NOT TARGET dem_protocol)
  message(STATUS "dem2d: no CLI11 or fmt: the app is not built")
  return()
endif()
add_library(dem_app STATIC scene.cpp summary.cpp state.cpp signals.cpp results.cpp run.cpp)
# toml++ is used only in these files, which include no Kokkos: under nvcc_wrapper (CUDA
# builds) they are compiled by the host compiler alone, since nvcc cannot parse toml++.
dem_host_only(scene.cpp summary.cpp)
# summary.json names the code (git describe at configure time) and the build.
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE dem_version OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT dem_version)
  set(dem_version "unknown")
endif()
set(dem_build "${CMAKE_BUILD_TYPE} ${DEM_BACKEND} real=${DEM_REAL} native=${DEM_NATIVE} ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
configure_file(build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/build_info.hpp @ONLY)
target_include_directories(dem_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dem_app PUBLIC dem_checkpoint dem_state_files dem_protocol tomlplusplus::tomlplusplus fmt::fmt)
add_executable(dem_biaxial main.cpp)
set_target_properties(dem_biaxial PROPERTIES OUTPUT_NAME dem-biaxial)
target_include_directories(dem_biaxial PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dem_biaxial PRIVATE dem_app CLI11::CLI11)
