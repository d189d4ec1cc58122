# The study engine (study/: Snakemake, locally and on Slurm) over the app and the analyzer.
# How study/slurm_status.py reads Slurm's job states (stand-ins for scontrol and sacct: no
# Slurm, no root): held and launch-failed jobs fail with Slurm's reason.
add_test(NAME study_slurm_status_states
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_status.sh ${CMAKE_CURRENT_BINARY_DIR}/slurm_status)
set_tests_properties(study_slurm_status_states PROPERTIES TIMEOUT 60)

find_program(DEM_SNAKEMAKE snakemake)
if(NOT DEM_SNAKEMAKE)
  message(WARNING "snakemake not found (Debian: snakemake; scripts/setup installs it): no study tests")
  return()
endif()
add_test(NAME study_local_runs_resume_and_aggregate
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/local.sh $<TARGET_FILE:dem_biaxial> $<TARGET_FILE:dem_analyze>
          ${CMAKE_CURRENT_BINARY_DIR}/local)
set_tests_properties(study_local_runs_resume_and_aggregate PROPERTIES TIMEOUT 300)

# A real one-node Slurm on this machine: needs root (packages, slurmd). On by default
# when configured as root, as CI is. slurm.sh works in a folder over 150 characters deep
# below WORKDIR, with a space, whatever the build folder's depth.
execute_process(COMMAND id -u OUTPUT_VARIABLE DEM_UID OUTPUT_STRIP_TRAILING_WHITESPACE)
if(DEM_UID STREQUAL "0")
  set(DEM_TEST_SLURM_DEFAULT ON)
else()
  set(DEM_TEST_SLURM_DEFAULT OFF)
endif()
option(DEM_TEST_SLURM "Test studies on a one-node Slurm started on this machine (needs root)" ${DEM_TEST_SLURM_DEFAULT})
if(DEM_TEST_SLURM)
  add_test(NAME study_slurm_one_node_cluster
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm.sh $<TARGET_FILE:dem_biaxial> $<TARGET_FILE:dem_analyze>
            ${CMAKE_CURRENT_BINARY_DIR}/slurm)
  set_tests_properties(study_slurm_one_node_cluster PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
endif()
