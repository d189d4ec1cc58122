// GoogleTest main that brings Kokkos up once for the whole test binary.
// Kokkos 3.4 has no ScopeGuard, so initialize/finalize are called by hand.
#include <gtest/gtest.h>

#include <Kokkos_Core.hpp>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // gtest_discover_tests runs the binary with --gtest_list_tests and parses its stdout;
  // Kokkos' OpenMP backend may print warnings there (OMP_PROC_BIND unset), which would
  // register bogus tests. Listing needs no Kokkos, so it is skipped then.
#ifdef GTEST_FLAG_GET
  const bool listing = GTEST_FLAG_GET(list_tests);
#else
  const bool listing = ::testing::GTEST_FLAG(list_tests);
#endif
  if (listing) return RUN_ALL_TESTS();
  Kokkos::initialize(argc, argv);
  int rc = 0;
  {
    rc = RUN_ALL_TESTS();
  }
  Kokkos::finalize();
  return rc;
}
