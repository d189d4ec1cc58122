cmake_minimum_required(VERSION 3.16)
project(dem2d VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(DEM_REAL "double" CACHE STRING "Floating-point type of the kernels: double, float, or mixed (the contact law in float; positions, cell and sums in double)")
set_property(CACHE DEM_REAL PROPERTY STRINGS double float mixed)
set(DEM_KOKKOS_SOURCE "" CACHE PATH "Kokkos source tree to build in-tree (else find_package)")
set(DEM_BACKEND "OpenMP" CACHE STRING "Backend for an in-tree Kokkos: OpenMP, Serial or CUDA")
option(DEM_MPI "Domain decomposition over MPI ranks (Open MPI): mpirun -np P dem-biaxial SCENE" OFF)
option(DEM_BUILD_TESTS "Build the tests" ON)
option(DEM_BUILD_PERF "Build the benchmarks" ON)
option(DEM_BUILD_APP "Build the biaxial app" ON)
set(DEM_SERIAL_BUILD_DIR "" CACHE PATH "A Serial build of this project, compared against in the tests")
set(DEM_FLOAT_BUILD_DIR "" CACHE PATH "A single-precision (DEM_REAL=float) build, whose dem-trajectory the tests compare against")
set(DEM_MIXED_BUILD_DIR "" CACHE PATH "A mixed-precision (DEM_REAL=mixed) build, whose dem-trajectory the tests compare against")

if(DEM_KOKKOS_SOURCE)
  set(Kokkos_ENABLE_SERIAL ON CACHE BOOL "")
  if(DEM_BACKEND STREQUAL "OpenMP")
    set(Kokkos_ENABLE_OPENMP ON CACHE BOOL "")
  elseif(DEM_BACKEND STREQUAL "CUDA")
    set(Kokkos_ENABLE_CUDA ON CACHE BOOL "")
    set(Kokkos_ENABLE_CUDA_LAMBDA ON CACHE BOOL "")
  endif()
  add_subdirectory(${DEM_KOKKOS_SOURCE} ${CMAKE_BINARY_DIR}/kokkos EXCLUDE_FROM_ALL)
else()
  find_package(Kokkos REQUIRED)
endif()
message(STATUS "dem2d: Kokkos ${Kokkos_VERSION}, devices: ${Kokkos_DEVICES}, real = ${DEM_REAL}")
# A CUDA build is one on a Kokkos with CUDA, never the host build under another name.
if(DEM_BACKEND STREQUAL "CUDA" AND NOT DEM_KOKKOS_SOURCE)
  if(NOT "CUDA" IN_LIST Kokkos_DEVICES)
    message(FATAL_ERROR "DEM_BACKEND=CUDA, but this Kokkos (${Kokkos_DIR}) has devices ${Kokkos_DEVICES}, no CUDA: "
                        "give a Kokkos built with Kokkos_ENABLE_CUDA=ON (Kokkos_ROOT) or a source tree (DEM_KOKKOS_SOURCE)")
  endif()
  # Kokkos 3.x makes device lambdas an option (always on from 4.0).
  if(Kokkos_VERSION VERSION_LESS 4.0 AND NOT "CUDA_LAMBDA" IN_LIST Kokkos_OPTIONS AND NOT Kokkos_ENABLE_CUDA_LAMBDA)
    message(FATAL_ERROR "this Kokkos has CUDA without device lambdas: rebuild it with Kokkos_ENABLE_CUDA_LAMBDA=ON")
  endif()
  message(STATUS "dem2d: CUDA build for Kokkos architecture(s) ${Kokkos_ARCH}")
endif()

# Host (CPU) builds: code for this machine's CPU by default, and the flags that let the
# compiler vectorise the pair loop (DEM_SIMD) without changing any result: no
# floating-point contraction (FMA would round differently), no errno from sqrt (a branch
# per call otherwise), no trapping floating-point (lets selects be evaluated on every
# lane). None of these permits reassociation or other value-changing transformations.
option(DEM_NATIVE "Host builds: compile for this machine's CPU (-march=native)" ON)
if(NOT DEM_BACKEND STREQUAL "CUDA" AND NOT "CUDA" IN_LIST Kokkos_DEVICES AND NOT "HIP" IN_LIST Kokkos_DEVICES)
  include(CheckCXXCompilerFlag)
  set(dem_host_flags -ffp-contract=off -fno-math-errno -fno-trapping-math)
  if(DEM_NATIVE)
    list(APPEND dem_host_flags -march=native)
  endif()
  foreach(flag IN LISTS dem_host_flags)
    string(MAKE_C_IDENTIFIER "DEM_HAVE${flag}" var)
    check_cxx_compiler_flag(${flag} ${var})
    if(${var})
      add_compile_options(${flag})
    endif()
  endforeach()
endif()

# Sources that include no Kokkos header (and may include ones nvcc cannot parse, such as
# toml++'s): under Kokkos' nvcc_wrapper (CUDA builds) the host compiler alone compiles them.
function(dem_host_only)
  if(CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
    set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS --host-only)
  endif()
endfunction()

add_subdirectory(kernels)
add_subdirectory(protocol)
add_subdirectory(analysis)
add_subdirectory(app)  # the app itself only with DEM_BUILD_APP
if(DEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEM_BUILD_PERF)
  add_subdirectory(perf)
endif()
