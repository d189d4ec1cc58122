// Shear-band detection on imposed periodic simple-shear bands of known direction,
// position and width, in a rectangular cell (L1 = 48 axial, L2 = 60) and along (1, 2)
// and (2, 1) in a sheared cell: found within a few degrees and within one diameter; no
// band in a homogeneous field.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "bands.hpp"
#include "construct.hpp"
#include "local_strain.hpp"

namespace analysis {
namespace {

struct Field {
  Snapshot sn;
  std::vector<Vec2> s;
  std::vector<double> eps_q;
};

Mat2 cell() {
  Mat2 h;
  h << 48, 0, 0, 60;
  return h;
}

// Reference grid, the imposed band slips, a macroscopic strain F and a random
// non-affine noise of 0.02 <d>; returns the local strain invariant field.
Field field_with(const std::vector<test::Slip>& slips, unsigned seed, const Mat2& h_ref = cell()) {
  Field f;
  f.sn = test::grid_assembly(h_ref, 48, 60, 0.2, seed);
  Mat2 F;
  F << 0.98, 0, 0, 1.01;
  test::apply_slips(f.sn, slips, F, 0.02, seed + 100);
  std::vector<double> rad;
  for (const auto& p : f.sn.p) { rad.push_back(p.r); f.s.push_back(p.s); }
  const Config ref = reference_config(f.sn), cur = current_config(f.sn);
  f.eps_q = local_strain(ref, cur, find_pairs(ref, rad, 0.5)).eps_q();
  return f;
}

TEST(Bands, FindsOneImposedBandAngleWidthPosition) {
  const Direction d = make_direction(cell(), 1, 1);  // 38.66 deg, period 37.48
  const double start = 10, width = 6;
  const Field f = field_with({{d, {start}, width, 0.3}}, 11);
  const BandResult r = detect_bands(f.sn.h, f.s, f.eps_q, BandOptions{});
  ASSERT_GE(r.families.size(), 1u);
  const Family& fam = r.families.front();
  EXPECT_EQ(fam.dir().p, 1);
  EXPECT_EQ(fam.dir().q, 1);
  // The band has moved with the macroscopic strain: expected angle in the current cell.
  const double expect = make_direction(f.sn.h, 1, 1).angle_deg;
  EXPECT_NEAR(fam.dir().angle_deg, expect, 1e-9);
  EXPECT_NEAR(fam.measured_angle_deg, expect, 3.0);
  ASSERT_EQ(fam.bands.size(), 1u);
  // Band positions and widths scale with the current period.
  const double scale = fam.dir().period / d.period;
  EXPECT_NEAR(fam.bands[0].width, width * scale, 1.0);
  double c = fam.bands[0].center_w - (start + width / 2) * scale;
  c -= std::round(c / fam.dir().period) * fam.dir().period;
  EXPECT_NEAR(c, 0, 1.0);
  EXPECT_NEAR(fam.area_fraction(), width / d.period, 1.0 / d.period);
  EXPECT_EQ(r.families.size(), 1u);  // no second family in a single-direction field
  EXPECT_NEAR(r.scan.best(), expect, 3.0);
}

TEST(Bands, CountsTwoParallelBands) {
  const Direction d = make_direction(cell(), 1, -1);  // 141.34 deg
  const Field f = field_with({{d, {4, 22}, 4, 0.4}}, 12);
  const BandResult r = detect_bands(f.sn.h, f.s, f.eps_q, BandOptions{});
  ASSERT_GE(r.families.size(), 1u);
  const Family& fam = r.families.front();
  EXPECT_EQ(fam.dir().p, 1);
  EXPECT_EQ(fam.dir().q, -1);
  EXPECT_NEAR(fam.measured_angle_deg, make_direction(f.sn.h, 1, -1).angle_deg, 3.0);
  ASSERT_EQ(fam.bands.size(), 2u);
  const double scale = fam.dir().period / d.period;
  for (const auto& b : fam.bands) EXPECT_NEAR(b.width, 4 * scale, 1.0);
}

TEST(Bands, FindsConjugateFamilies) {
  const Direction a = make_direction(cell(), 1, 1), b = make_direction(cell(), 1, -1);
  const Field f = field_with({{a, {8}, 5, 0.3}, {b, {20}, 5, 0.25}}, 13);
  const BandResult r = detect_bands(f.sn.h, f.s, f.eps_q, BandOptions{});
  ASSERT_EQ(r.families.size(), 2u);
  const int first = r.families[0].dir().q == 1 ? 0 : 1;
  EXPECT_EQ(r.families[size_t(first)].dir().q, 1);
  EXPECT_EQ(r.families[size_t(1 - first)].dir().q, -1);
  EXPECT_NEAR(r.families[size_t(first)].measured_angle_deg, make_direction(f.sn.h, 1, 1).angle_deg, 3.0);
  EXPECT_NEAR(r.families[size_t(1 - first)].measured_angle_deg, make_direction(f.sn.h, 1, -1).angle_deg, 3.0);
  for (const auto& fam : r.families) {
    EXPECT_EQ(fam.bands.size(), 1u);
    for (const auto& band : fam.bands) EXPECT_NEAR(band.width, 5 * fam.dir().period / a.period, 1.0);
  }
  const double fa = r.families[0].area_fraction(), fb = r.families[1].area_fraction();
  EXPECT_NEAR(r.area_fraction(), fa + fb - fa * fb, 1e-12);
}

// A sheared cell (both off-diagonal terms, of different size and sign): the cell
// vectors are u = (48, -6) and v = (10, 60). The lattice direction (p, q) is
// a = h (p, q) = p u + q v, at atan2(a1, a2) to the horizontal, with period det h / |a|;
// for a diagonal cell h and h^T agree, here they do not, so a transposed h, or the
// normal taken from h^-1 instead of h^-T, puts the band elsewhere.
Mat2 sheared_cell() {
  Mat2 h;
  h << 48, 10, -6, 60;
  return h;
}

// The analytic angle of the lattice direction (p, q) of the cell h, degrees in [0, 180).
double lattice_angle_deg(const Mat2& h, int p, int q) {
  const double a1 = p * h(0, 0) + q * h(0, 1), a2 = p * h(1, 0) + q * h(1, 1);
  const double t = std::atan2(a1, a2) * 180.0 / kPi;
  return t < 0 ? t + 180.0 : t;
}

class ShearedCellBand : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(ShearedCellBand, FindsTheLatticeDirectionAndItsAngle) {
  const auto [p, q] = GetParam();
  const Mat2 h0 = sheared_cell();
  const Direction d = make_direction(h0, p, q);
  // The imposed band: (1, 2) at 30.8 deg, period 22.2; (2, 1) at 65.6 deg, period 25.3.
  const double period0 = std::abs(h0.determinant()) / (h0 * Vec2(p, q)).norm();
  ASSERT_NEAR(d.period, period0, 1e-9);
  ASSERT_NEAR(d.angle_deg, lattice_angle_deg(h0, p, q), 1e-9);
  const double start = 7, width = 6;
  const Field f = field_with({{d, {start}, width, 0.3}}, 21 + unsigned(p), h0);
  // The slip and the macroscopic strain moved the cell; still sheared.
  EXPECT_GT(std::abs(f.sn.h(0, 1)), 5);
  EXPECT_GT(std::abs(f.sn.h(1, 0)), 2);
  const BandResult r = detect_bands(f.sn.h, f.s, f.eps_q, BandOptions{});
  ASSERT_GE(r.families.size(), 1u);
  const Family& fam = r.families.front();
  EXPECT_EQ(fam.dir().p, p);
  EXPECT_EQ(fam.dir().q, q);
  const double expect = lattice_angle_deg(f.sn.h, p, q);  // in the current cell
  EXPECT_NEAR(fam.dir().angle_deg, expect, 1e-9);
  EXPECT_NEAR(fam.measured_angle_deg, expect, 3.0);
  EXPECT_NEAR(r.scan.best(), expect, 3.0);
  ASSERT_EQ(fam.bands.size(), 1u);
  const double period = std::abs(f.sn.h.determinant()) / (f.sn.h * Vec2(p, q)).norm();
  EXPECT_NEAR(fam.dir().period, period, 1e-9);
  const double scale = period / period0;
  EXPECT_NEAR(fam.bands[0].width, width * scale, 1.0);
  double c = fam.bands[0].center_w - (start + width / 2) * scale;
  c -= std::round(c / period) * period;
  EXPECT_NEAR(c, 0, 1.0);
  EXPECT_EQ(r.families.size(), 1u);
}

INSTANTIATE_TEST_SUITE_P(Directions, ShearedCellBand,
                         ::testing::Values(std::make_pair(1, 2), std::make_pair(2, 1)),
                         [](const auto& info) {
                           return "p" + std::to_string(info.param.first) + "_q" + std::to_string(info.param.second);
                         });

TEST(Bands, NoBandInAHomogeneousField) {
  const Field f = field_with({}, 14);
  const BandResult r = detect_bands(f.sn.h, f.s, f.eps_q, BandOptions{});
  EXPECT_TRUE(r.families.empty());
  EXPECT_LT(r.area_fraction(), 1e-12);
}

TEST(Bands, ProfileOfAStepFieldHasItsWidth) {
  // Directly on the periodic profile: a field 1 inside a strip of width 7 along (1, 2), 0 outside.
  const Mat2 h = cell();
  const Direction d = make_direction(h, 1, 2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<Vec2> s;
  std::vector<double> f;
  for (int k = 0; k < 20000; ++k) {
    const Vec2 x(U(rng), U(rng));
    const double w = d.phi(x) * d.period;
    s.push_back(x);
    f.push_back(w > 3 && w < 10 ? 1.0 : 0.0);
  }
  const Profile pr = periodic_profile(d, s, f, ProfileOptions{});
  EXPECT_GT(pr.contrast, 0.9);
  const auto bands = find_bands(pr, 0.5, 4);
  ASSERT_EQ(bands.size(), 1u);
  EXPECT_NEAR(bands[0].width, 7, 0.3);
  EXPECT_NEAR(bands[0].left_w, 3, 0.3);
  EXPECT_TRUE(bands[0].contains(6.5 + 5 * d.period, d.period));
  EXPECT_FALSE(bands[0].contains(12, d.period));
}

}  // namespace
}  // namespace analysis
