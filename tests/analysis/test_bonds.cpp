// Broken bonds: tracked through boundary crossings, placed at their current midpoint,
// and counted inside imposed bands against the bands' area fraction.
#include <gtest/gtest.h>

#include <random>

#include "bands.hpp"
#include "cracks.hpp"
#include "construct.hpp"

namespace analysis {
namespace {

// All pairs of the reference grid closer than 1.2 as cohesive contacts of an "iso" state.
Snapshot with_bonds(Snapshot sn) {
  std::vector<double> r;
  for (const auto& p : sn.p) r.push_back(p.r);
  const Config ref = reference_config(sn);
  for (const auto& pr : find_pairs(ref, r, 0.2)) {
    Contact c;
    c.i = pr.i; c.j = pr.j; c.cohesive = true;
    c.xi = sn.p[size_t(pr.i)].x;
    c.l = ref.branch(pr.i, pr.j, pr.k);
    sn.c.push_back(c);
  }
  return sn;
}

TEST(Bonds, BondAcrossTheBoundaryKeepsItsIdentityAndMidpoint) {
  Mat2 h;
  h << 10, 0, 0, 10;
  Snapshot iso;
  iso.h = iso.h_ref = h;
  for (int k = 0; k < 2; ++k) {
    Particle p;
    p.gid = k;
    p.s = Vec2(k ? 0.96 : 0.02, 0.5);
    p.im = {k ? -1 : 2, 0};
    p.s0 = p.s + p.im.cast<double>();
    p.x = h * p.s;
    iso.p.push_back(p);
  }
  Contact c;
  c.i = 0; c.j = 1; c.cohesive = true;
  iso.c.push_back(c);
  const auto bonds = bonds_of(iso);
  ASSERT_EQ(bonds.size(), 1u);
  // Particle 0 moves across the face x = 0; the bond breaks.
  Snapshot now = iso;
  now.c.clear();
  now.p[0].s = Vec2(0.99, 0.5);
  now.p[0].im = {1, 0};
  const BrokenBonds b = broken_bonds(bonds, now);
  ASSERT_EQ(b.where.size(), 1u);
  EXPECT_NEAR(b.where[0].x(), 0.975, 1e-12);  // between 0.96 and -0.01 + 1
  EXPECT_NEAR(b.where[0].y(), 0.5, 1e-12);
  // Still cohesive: not broken.
  now.c = iso.c;
  EXPECT_TRUE(broken_bonds(bonds, now).where.empty());
  // A touching contact that is not cohesive counts as broken.
  now.c[0].cohesive = false;
  EXPECT_EQ(broken_bonds(bonds, now).where.size(), 1u);
}

TEST(Bonds, BrokenBondsConcentrateInTheImposedBand) {
  Mat2 h;
  h << 48, 0, 0, 60;
  const Snapshot iso = with_bonds(test::grid_assembly(h, 48, 60, 0.2, 21));
  const auto bonds = bonds_of(iso);
  ASSERT_GT(bonds.size(), 4000u);
  const Direction d = make_direction(h, 1, 1);
  // Band field: 1 in a strip of width 6, 0 elsewhere; bonds break inside it, and 5 % outside.
  Snapshot now = iso;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(0, 1);
  auto inside_strip = [&](const Vec2& s) { const double w = d.phi(s) * d.period; return w > 12 && w < 18; };
  now.c.clear();
  for (const auto& c : iso.c) {
    const Vec2 mid = wrap01(Vec2(h.inverse() * (c.xi + 0.5 * c.l)));
    if (inside_strip(mid) || U(rng) < 0.05) continue;  // broken: no longer listed
    now.c.push_back(c);
  }
  std::vector<Vec2> s;
  std::vector<double> f;
  for (const auto& p : now.p) { s.push_back(p.s); f.push_back(inside_strip(p.s) ? 1.0 : 0.0); }
  const BandResult br = detect_bands(h, s, f, BandOptions{});
  ASSERT_EQ(br.families.size(), 1u);
  const BrokenBonds b = broken_bonds(bonds, now);
  const CrackStats st = crack_stats(br, b, bond_midpoints(bonds, now));
  const double area = 6 / d.period;
  EXPECT_NEAR(st.area_fraction, area, 0.03);
  EXPECT_EQ(st.bonds, int(bonds.size()));
  // Expected share inside: area / (area + 0.05 (1 - area)).
  EXPECT_NEAR(st.broken_fraction_inside(), area / (area + 0.05 * (1 - area)), 0.06);
  EXPECT_GT(st.broken_share_inside(), 0.9);
  EXPECT_NEAR(st.broken_share_outside(), 0.05, 0.02);
  EXPECT_GT(st.enrichment(), 3);
}

}  // namespace
}  // namespace analysis
