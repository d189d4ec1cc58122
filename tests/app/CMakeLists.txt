# Scene parsing and the app's handling of bad input.
if(TARGET dem_app)
  add_executable(dem_app_tests test_scene.cpp)
  target_link_libraries(dem_app_tests PRIVATE dem_app GTest::gtest_main)
  target_compile_definitions(dem_app_tests PRIVATE DEM_BIAXIAL_EXE="$<TARGET_FILE:dem_biaxial>")
  add_dependencies(dem_app_tests dem_biaxial)
  gtest_discover_tests(dem_app_tests DISCOVERY_TIMEOUT 60)
endif()
