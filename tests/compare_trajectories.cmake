# Runs two dem-trajectory executables (each under its own environment) and compares
# their outputs with dem-trajectory-compare.
#   cmake -DEXE_A=... -DENV_A="VAR=value;..." -DEXE_B=... -DENV_B=... -DCOMPARE=...
#         -DTOL=1e-8 -DOUT=prefix [-DSTEPS=2000] -P compare_trajectories.cmake
foreach(var EXE_A EXE_B COMPARE TOL OUT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "compare_trajectories.cmake: ${var} not set")
  endif()
endforeach()
if(NOT DEFINED STEPS)
  set(STEPS 2000)
endif()
foreach(side A B)
  if(NOT EXISTS "${EXE_${side}}")
    message(FATAL_ERROR "dem-trajectory not found: ${EXE_${side}}")
  endif()
  execute_process(
    COMMAND ${CMAKE_COMMAND} -E env OMP_PROC_BIND=false ${ENV_${side}} "${EXE_${side}}" "${OUT}_${side}.txt" ${STEPS}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${side}: ${EXE_${side}} (${ENV_${side}}): ${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${EXE_${side}} failed (${rc}): ${out} ${err}")
  endif()
endforeach()
execute_process(COMMAND "${COMPARE}" "${OUT}_A.txt" "${OUT}_B.txt" ${TOL}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "trajectories differ beyond ${TOL}")
endif()
