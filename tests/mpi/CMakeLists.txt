add_executable(dem_mpi_tests main.cpp test_mpi_pairs.cpp test_mpi_trajectory.cpp)
target_link_libraries(dem_mpi_tests PRIVATE dem_kernels GTest::gtest)
target_include_directories(dem_mpi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
# mpirun as root (CI containers) needs Open MPI's consent; --oversubscribe: more ranks
# than cores.
set(DEM_MPI_ENV "OMP_NUM_THREADS=1;OMP_PROC_BIND=false;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
    CACHE INTERNAL "")
set(DEM_MPIRUN ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} CACHE INTERNAL "")
foreach(np 1 2 4)
  add_test(NAME mpi_kernels_${np}_ranks COMMAND ${DEM_MPIRUN} ${np} $<TARGET_FILE:dem_mpi_tests>)
  set_tests_properties(mpi_kernels_${np}_ranks PROPERTIES ENVIRONMENT "${DEM_MPI_ENV}" TIMEOUT 300 LABELS mpi)
endforeach()

# The app over ranks: the quick scene on 1, 2, 4 ranks, kill and resume on other rank
# counts, a failing rank (tests/mpi/app_runs.sh).
if(TARGET dem_biaxial)
  string(REPLACE ";" " " mpirun "${DEM_MPIRUN}")
  foreach(check quick kill_resume failure)
    add_test(NAME mpi_app_${check}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_runs.sh "${mpirun}" $<TARGET_FILE:dem_biaxial>
              ${PROJECT_SOURCE_DIR}/scenes/quick.toml ${CMAKE_CURRENT_BINARY_DIR}/app_${check} ${check})
    set_tests_properties(mpi_app_${check} PROPERTIES ENVIRONMENT "${DEM_MPI_ENV}" TIMEOUT 600 LABELS mpi)
  endforeach()
endif()
