// The per-particle field registry (Particles::for_each_field): it holds every array of
// Particles, and re-sorting moves each of them.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "particles.hpp"

namespace dem {
namespace {

TEST(Particles, RegistryHoldsEveryArray) {
  Particles p(3);
  size_t bytes = 0;
  std::set<std::string> names;
  p.for_each_field([&](const char* name, const auto& v) {
    bytes += sizeof(v);
    names.insert(name);
    EXPECT_EQ(v.extent(0), 3u) << name;
  });
  EXPECT_EQ(names.size(), 14u);
  // Besides the arrays, Particles holds n and the material (8 bytes each with padding): a
  // View left out of the registry (at least 16 bytes) would show here.
  EXPECT_LE(sizeof(Particles) - bytes, 16u);
}

TEST(Particles, PermuteMovesEveryField) {
  const int n = 5;
  Particles p(n);
  // Field f, particle i, component c holds 100 f + 10 i + c.
  int f = 0;
  p.for_each_field([&](const char*, auto& v) {
    auto h = Kokkos::create_mirror_view(v);
    for (int i = 0; i < n; ++i) {
      if constexpr (std::decay_t<decltype(v)>::rank == 1) h(i) = 100 * f + 10 * i;
      else { h(i, 0) = 100 * f + 10 * i; h(i, 1) = 100 * f + 10 * i + 1; }
    }
    Kokkos::deep_copy(v, h);
    ++f;
  });
  const std::vector<int> order{3, 0, 4, 1, 2};
  View1<int> perm("perm", n);
  auto hp = Kokkos::create_mirror_view(perm);
  for (int k = 0; k < n; ++k) hp(k) = order[size_t(k)];
  Kokkos::deep_copy(perm, hp);
  p.permute(perm);
  f = 0;
  p.for_each_field([&](const char* name, const auto& v) {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    for (int k = 0; k < n; ++k) {
      const double want = 100 * f + 10 * order[size_t(k)];
      // Braces around each branch: nvcc cannot parse a bare EXPECT_EQ before an else.
      if constexpr (std::decay_t<decltype(v)>::rank == 1) {
        EXPECT_EQ(double(h(k)), want) << name << " " << k;
      } else {
        EXPECT_EQ(double(h(k, 0)), want) << name << " " << k;
        EXPECT_EQ(double(h(k, 1)), want + 1) << name << " " << k;
      }
    }
    ++f;
  });
}

}  // namespace
}  // namespace dem
