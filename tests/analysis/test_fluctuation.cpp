// Displacement fluctuation (paper eq. 4): zero for an affine deformation whatever the
// boundary crossings and image counts; equal to the imposed non-affine displacement.
#include <gtest/gtest.h>

#include <random>

#include "construct.hpp"
#include "fluctuation.hpp"

namespace analysis {
namespace {

Mat2 sheared_cell() {
  Mat2 h;
  h << 30, 4, -2, 25;
  return h;
}

TEST(Fluctuation, AffineDeformationGivesZero) {
  Snapshot sn = test::grid_assembly(sheared_cell(), 20, 16, 0.3, 1);
  Mat2 F;
  F << 0.93, 0.04, -0.03, 1.06;
  // A rigid translation on top moves most particles across the boundary.
  test::deform(sn, F * sn.h_ref, [&](const Vec2&) { return Vec2(7.3, -11.1); });
  int crossed = 0;
  for (const auto& p : sn.p) {
    const Vec2 t(7.3, -11.1);
    const Vec2 du = fluctuation(sn.h, p.s, p.im, p.s0);
    const Vec2 du2 = fluctuation_from_displacement(sn.h, sn.h_ref, p.s, p.im, p.s0);
    // A uniform translation is a (non-affine-free) rigid shift: du equals it exactly.
    EXPECT_NEAR((du - t).norm(), 0, 1e-10);
    EXPECT_NEAR((du2 - t).norm(), 0, 1e-10);
    const Int2 im0 = p.s0.array().floor().cast<int>();
    crossed += (p.im - im0).cwiseAbs().maxCoeff() > 0;
  }
  EXPECT_GT(crossed, 50);

  Snapshot pure = test::grid_assembly(sheared_cell(), 20, 16, 0.3, 2);
  test::deform(pure, F * pure.h_ref, [](const Vec2&) { return Vec2(0, 0); });
  for (const auto& du : fluctuations(pure)) EXPECT_LT(du.norm(), 1e-10);
}

TEST(Fluctuation, RecoversImposedNonAffineDisplacement) {
  Snapshot sn = test::grid_assembly(sheared_cell(), 20, 16, 0.3, 3);
  Mat2 F;
  F << 0.95, 0.0, 0.0, 1.04;
  // A smooth periodic field of amplitude 2 <d>: particles near the faces cross them.
  const Mat2 hr = sn.h_ref, hri = hr.inverse();
  auto u = [&](const Vec2& r0) {
    const Vec2 s = hri * r0;
    return Vec2(2 * std::sin(2 * kPi * s.y()), -1.5 * std::cos(2 * kPi * s.x()));
  };
  test::deform(sn, F * hr, u);
  const auto du = fluctuations(sn);
  for (const auto& p : sn.p) {
    const Vec2 expect = u(hr * p.s0);
    EXPECT_NEAR((du[size_t(p.gid)] - expect).norm(), 0, 1e-10);
    EXPECT_NEAR((fluctuation_from_displacement(sn.h, sn.h_ref, p.s, p.im, p.s0) - expect).norm(), 0, 1e-10);
  }
  EXPECT_LT(fluctuation_file_mismatch(sn), 1e-12);
}

}  // namespace
}  // namespace analysis
