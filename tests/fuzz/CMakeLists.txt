# Fuzz targets of the scene parser and the checkpoint reader. With DEM_FUZZ (clang,
# scripts/fuzz) they are libFuzzer executables; in every build, replay_<target> runs the
# committed corpus folder (seeds and every crash found so far) as a regression test
# (fuzz_regressions_<target>; the sanitize preset runs it under ASan + UBSan). The
# replay takes the folder itself, so a file added to it is replayed without
# reconfiguring, and it fails on a missing or empty folder
# (fuzz_replay_refuses_no_inputs_<target> checks that).
option(DEM_FUZZ "Build the libFuzzer targets (clang)" OFF)
set(dem_fuzz_empty ${CMAKE_CURRENT_BINARY_DIR}/empty_corpus)
foreach(t scene checkpoint)
  if(DEM_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE dem_app)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
  add_executable(replay_${t} fuzz_${t}.cpp replay.cpp)
  target_link_libraries(replay_${t} PRIVATE dem_app)
  add_test(NAME fuzz_regressions_${t} COMMAND replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(fuzz_regressions_${t} PROPERTIES
    ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=1")
  add_test(NAME fuzz_replay_refuses_no_inputs_${t}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_refuses.sh $<TARGET_FILE:replay_${t}> ${dem_fuzz_empty})
  set_tests_properties(fuzz_replay_refuses_no_inputs_${t} PROPERTIES
    ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=1")
endforeach()
