find_package(GTest REQUIRED)
include(GoogleTest)

# Physics tests: each checks a number against physics (an analytic result, a
# conservation law or a brute-force reference), never against recorded output.
set(DEM_TEST_SOURCES
  main.cpp
  test_normal_impact.cpp
  test_tangential.cpp
  test_cohesion.cpp
  test_energy.cpp
)
add_executable(dem_physics_tests ${DEM_TEST_SOURCES})
target_link_libraries(dem_physics_tests PRIVATE dem_kernels GTest::gtest)
gtest_discover_tests(dem_physics_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")
