# Scene parsing and the app's handling of bad input.
if(TARGET dem_app)
  add_executable(dem_app_tests ${PROJECT_SOURCE_DIR}/tests/main.cpp test_scene.cpp test_units.cpp test_measures.cpp test_outputs.cpp)
  target_link_libraries(dem_app_tests PRIVATE dem_app GTest::gtest)
  # What a scene's stages report against what they ask for (runs of the app; nlohmann-json reads summary.json).
  find_package(nlohmann_json 3 QUIET)
  if(TARGET nlohmann_json::nlohmann_json)
    target_sources(dem_app_tests PRIVATE test_semantics.cpp)
    target_link_libraries(dem_app_tests PRIVATE nlohmann_json::nlohmann_json)
  endif()
  target_compile_definitions(dem_app_tests PRIVATE DEM_BIAXIAL_EXE="$<TARGET_FILE:dem_biaxial>"
                             DEM_SCENE_DOC="${PROJECT_SOURCE_DIR}/docs/scene.md" DEM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  add_dependencies(dem_app_tests dem_biaxial)
  gtest_discover_tests(dem_app_tests DISCOVERY_TIMEOUT 60)
endif()

# Checkpoint and restart: interrupted (SIGKILL, SIGTERM) and resumed runs repeat the
# uninterrupted one byte for byte; damaged checkpoints are refused.
if(TARGET dem_biaxial)
  add_test(NAME app_resume_after_kill_and_term
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh $<TARGET_FILE:dem_biaxial> ${CMAKE_CURRENT_BINARY_DIR}/resume)
  set_tests_properties(app_resume_after_kill_and_term PROPERTIES TIMEOUT 300)
endif()

# The checkpoint format and the solver state's round trip through it.
if(TARGET dem_app)
  add_executable(dem_checkpoint_tests ${PROJECT_SOURCE_DIR}/tests/main.cpp test_checkpoint.cpp)
  target_link_libraries(dem_checkpoint_tests PRIVATE dem_app GTest::gtest)
  gtest_discover_tests(dem_checkpoint_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")
endif()

# The scene format's stage form gives the rows of the code before stages, byte for byte.
if(TARGET dem_biaxial)
  add_test(NAME app_stages_reproduce_the_fixed_protocol
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/same_as_before.sh $<TARGET_FILE:dem_biaxial> ${CMAKE_CURRENT_BINARY_DIR}/same_as_before)
  set_tests_properties(app_stages_reproduce_the_fixed_protocol PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_PROC_BIND=false")
endif()
