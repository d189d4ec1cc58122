// Fabric anisotropy against analytic values: ~0 for isotropic normals, 2 for aligned
// ones, a for normals drawn from (1/pi)(1 + a cos 2(t - t0)); particle size statistics
// of a uniform distribution.
#include <gtest/gtest.h>

#include <random>

#include "fabric.hpp"

namespace analysis {
namespace {

std::vector<Vec2> normals_from(const std::vector<double>& deg) {
  std::vector<Vec2> n;
  for (double t : deg) n.push_back(direction_deg(t));
  return n;
}

TEST(Fabric, IsotropicSetHasSmallAnisotropy) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0, 360);
  std::vector<double> t(20000);
  for (auto& x : t) x = U(rng);
  const Fabric f = fabric_of(normals_from(t));
  EXPECT_NEAR(f.phi.trace(), 1, 1e-12);
  EXPECT_LT(f.anisotropy, 0.04);  // mean about sqrt(pi / N) = 0.0125
  const auto dens = orientation_density(normals_from(t), 36);
  double integral = 0;
  for (double d : dens) { integral += d * kPi / 36; EXPECT_NEAR(d, 1 / kPi, 0.06); }
  EXPECT_NEAR(integral, 1, 1e-12);
}

TEST(Fabric, AlignedSetHasAnisotropyTwo) {
  std::vector<double> t;
  for (int k = 0; k < 100; ++k) t.push_back(k % 2 ? 30.0 : 210.0);  // n and -n
  const Fabric f = fabric_of(normals_from(t));
  EXPECT_NEAR(f.anisotropy, 2, 1e-12);
  EXPECT_NEAR(f.major_angle_deg, 30, 1e-9);
  const Fabric g = fabric_of(normals_from({0, 90, 180, 270}));
  EXPECT_NEAR(g.anisotropy, 0, 1e-12);
}

TEST(Fabric, SampledDistributionGivesItsAnisotropy) {
  const double a = 0.5, t0 = 60;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(0, 180), V(0, 1 + a);
  std::vector<double> t;
  while (t.size() < 40000) {
    const double x = U(rng);
    if (V(rng) < 1 + a * std::cos(2 * (x - t0) * kPi / 180)) t.push_back(x);
  }
  const Fabric f = fabric_of(normals_from(t));
  EXPECT_NEAR(f.anisotropy, a, 0.03);
  EXPECT_NEAR(f.major_angle_deg, t0, 3);
  // The density follows the same law, bin by bin.
  const auto dens = orientation_density(normals_from(t), 18);
  for (size_t k = 0; k < dens.size(); ++k) {
    const double c = (k + 0.5) * 10;
    EXPECT_NEAR(dens[k], (1 + a * std::cos(2 * (c - t0) * kPi / 180)) / kPi, 0.05);
  }
}

TEST(Sizes, UniformDiameters) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.75, 1.25);
  std::vector<double> d(50000);
  for (auto& x : d) x = U(rng);
  const SizeStats s = size_stats(d, 10);
  EXPECT_NEAR(s.d_mean, 1, 0.005);
  EXPECT_NEAR(s.d_std, 0.5 / std::sqrt(12.0), 0.003);
  EXPECT_NEAR(s.d_min, 0.75, 0.001);
  EXPECT_NEAR(s.d_max, 1.25, 0.001);
  double total = 0;
  for (double c : s.count) { total += c; EXPECT_NEAR(c, 5000, 300); }
  EXPECT_EQ(total, 50000);
}

}  // namespace
}  // namespace analysis
