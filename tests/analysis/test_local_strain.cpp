// Local strain: uniform and equal to the imposed strain under a homogeneous affine
// deformation (also with particles crossing the boundary), no deviator for a rigid
// rotation, gamma/2 for a simple shear.
#include <gtest/gtest.h>

#include "construct.hpp"
#include "local_strain.hpp"

namespace analysis {
namespace {

std::vector<double> radii(const Snapshot& sn) {
  std::vector<double> r;
  for (const auto& p : sn.p) r.push_back(p.r);
  return r;
}

LocalStrain strain_after(const Mat2& F, const Vec2& shift, unsigned seed, Snapshot* out = nullptr) {
  Mat2 h;
  h << 24, 3, 0, 20;
  Snapshot sn = test::grid_assembly(h, 24, 20, 0.25, seed);
  test::deform(sn, F * sn.h_ref, [&](const Vec2&) { return shift; });
  const Config ref = reference_config(sn), cur = current_config(sn);
  const auto pairs = find_pairs(ref, radii(sn), 0.5);
  if (out) *out = sn;
  return local_strain(ref, cur, pairs);
}

TEST(LocalStrain, HomogeneousAffineGivesUniformImposedStrain) {
  Mat2 F;
  F << 0.96, 0.015, 0.03, 1.05;
  const StrainTensor e = strain_of(F);
  EXPECT_NEAR(e.e11, 0.04, 1e-15);
  EXPECT_NEAR(e.e22, -0.05, 1e-15);
  EXPECT_NEAR(e.e12, -0.0225, 1e-15);
  // A translation of several cells' worth of diameters: every pair crosses faces.
  const LocalStrain ls = strain_after(F, Vec2(13.7, -9.2), 4);
  int valid = 0;
  for (size_t i = 0; i < ls.eps.size(); ++i) {
    if (!ls.valid[i]) continue;
    ++valid;
    EXPECT_NEAR((ls.F[i] - F).norm(), 0, 1e-10);
    EXPECT_NEAR(ls.eps[i].e11, e.e11, 1e-10);
    EXPECT_NEAR(ls.eps[i].e22, e.e22, 1e-10);
    EXPECT_NEAR(ls.eps[i].e12, e.e12, 1e-10);
    EXPECT_NEAR(ls.eps[i].q(), e.q(), 1e-10);
    EXPECT_NEAR(ls.d2min[i], 0, 1e-18);
    EXPECT_GE(ls.neighbours[i], 3);
  }
  EXPECT_EQ(valid, int(ls.eps.size()));
}

TEST(LocalStrain, RigidRotationHasNoDeviator) {
  const double a = 7 * kPi / 180;
  Mat2 R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  const LocalStrain ls = strain_after(R, Vec2(0.3, 0.2), 5);
  for (size_t i = 0; i < ls.eps.size(); ++i) {
    ASSERT_TRUE(ls.valid[i]);
    EXPECT_NEAR(ls.eps[i].q(), 0, 1e-12);
    EXPECT_NEAR(ls.eps[i].v(), 2 * (1 - std::cos(a)), 1e-12);
  }
}

TEST(LocalStrain, SimpleShearInvariantIsHalfGamma) {
  const double g = 0.12;
  Mat2 F;
  F << 1, g, 0, 1;
  const LocalStrain ls = strain_after(F, Vec2(0, 0), 6);
  for (size_t i = 0; i < ls.eps.size(); ++i) {
    ASSERT_TRUE(ls.valid[i]);
    EXPECT_NEAR(ls.eps[i].q(), g / 2, 1e-12);
    EXPECT_NEAR(ls.eps[i].v(), 0, 1e-12);
  }
}

TEST(LocalStrain, LonelyParticleIsInvalid) {
  Mat2 h;
  h << 20, 0, 0, 20;
  Snapshot sn;
  sn.h = sn.h_ref = h;
  for (int k = 0; k < 3; ++k) {
    Particle p;
    p.gid = k;
    p.s = p.s0 = Vec2(0.1 + 0.3 * k, 0.5);
    sn.p.push_back(p);
  }
  const Config ref = reference_config(sn);
  const LocalStrain ls = local_strain(ref, ref, find_pairs(ref, radii(sn), 0.5));
  for (char v : ls.valid) EXPECT_FALSE(v);
  EXPECT_TRUE(std::isnan(ls.eps_q()[0]));
}

TEST(Pairs, CellListMatchesBruteForce) {
  Mat2 h;
  h << 30, 5, -3, 26;
  Snapshot sn = test::grid_assembly(h, 30, 26, 0.45, 7);
  const Config c = current_config(sn);
  const auto fast = find_pairs(c, radii(sn), 0.4);
  size_t brute = 0;
  for (int i = 0; i < sn.n(); ++i)
    for (int j = i + 1; j < sn.n(); ++j) {
      const Vec2 l = c.h * min_image(c.su[size_t(j)] - c.su[size_t(i)]);
      brute += l.norm() < sn.p[size_t(i)].r + sn.p[size_t(j)].r + 0.4;
    }
  EXPECT_EQ(fast.size(), brute);
  for (const auto& pr : fast) {
    const Vec2 l = c.branch(pr.i, pr.j, pr.k);
    EXPECT_LT(l.norm(), sn.p[size_t(pr.i)].r + sn.p[size_t(pr.j)].r + 0.4);
  }
}

}  // namespace
}  // namespace analysis
