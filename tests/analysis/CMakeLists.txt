# Analysis tests: constructed fields with known answers (affine deformations, imposed
# shear bands, analytic fabrics), never recorded output. Host only, a few seconds.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(dem_analysis_tests
  test_fluctuation.cpp
  test_local_strain.cpp
  test_directions.cpp
  test_bands.cpp
  test_fabric.cpp
  test_bonds.cpp
  test_io.cpp
)
target_link_libraries(dem_analysis_tests PRIVATE dem_analysis GTest::gtest GTest::gtest_main)
gtest_discover_tests(dem_analysis_tests DISCOVERY_TIMEOUT 60)
