# Fuzz targets of the scene parser and the checkpoint reader. With DEM_FUZZ (clang,
# scripts/fuzz) they are libFuzzer executables; in every build, replay_<target> runs the
# committed corpus (seeds and every crash found so far) as a regression test.
option(DEM_FUZZ "Build the libFuzzer targets (clang)" OFF)
foreach(t scene checkpoint)
  if(DEM_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE dem_app)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
  add_executable(replay_${t} fuzz_${t}.cpp replay.cpp)
  target_link_libraries(replay_${t} PRIVATE dem_app)
  file(GLOB inputs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}/*)
  add_test(NAME fuzz_regressions_${t} COMMAND replay_${t} ${inputs})
  set_tests_properties(fuzz_regressions_${t} PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=1")
endforeach()
