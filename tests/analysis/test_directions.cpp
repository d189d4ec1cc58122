// Admissible band directions: angles and periods of lattice directions, periodicity of
// the band coordinate.
#include <gtest/gtest.h>

#include <random>

#include "directions.hpp"

namespace analysis {
namespace {

TEST(Directions, DiagonalCellAnglesAndPeriods) {
  Mat2 h;
  h << 48, 0, 0, 60;  // L1 (axial, vertical) = 48, L2 = 60
  const Direction d11 = make_direction(h, 1, 1);
  EXPECT_NEAR(d11.angle_deg, std::atan(48.0 / 60.0) * 180 / kPi, 1e-12);
  EXPECT_NEAR(d11.period, 48.0 * 60.0 / std::hypot(48.0, 60.0), 1e-12);
  EXPECT_NEAR(make_direction(h, 1, -1).angle_deg, 180 - d11.angle_deg, 1e-12);
  EXPECT_NEAR(make_direction(h, 0, 1).angle_deg, 0, 1e-12);   // horizontal
  EXPECT_NEAR(make_direction(h, 1, 0).angle_deg, 90, 1e-12);  // vertical
  EXPECT_NEAR(make_direction(h, 1, 0).period, 60, 1e-12);
  EXPECT_NEAR(make_direction(h, 1, 2).angle_deg, std::atan(48.0 / 120.0) * 180 / kPi, 1e-12);

  const auto all = admissible_directions(h, 2, 1.0);
  // (0,1), (1,-2), (1,-1), (1,0), (1,1), (1,2), (2,-1), (2,1): 8 coprime directions.
  EXPECT_EQ(all.size(), 8u);
  for (size_t k = 1; k < all.size(); ++k) EXPECT_LE(all[k - 1].angle_deg, all[k].angle_deg);
  EXPECT_EQ(all[size_t(nearest_direction(all, 40.0))].p, 1);
  EXPECT_EQ(all[size_t(nearest_direction(all, 40.0))].q, 1);
  EXPECT_EQ(admissible_directions(h, 2, 30.0).size(), 4u);  // short periods dropped
}

TEST(Directions, BandCoordinateIsPeriodicAndConstantAlongTheBand) {
  Mat2 h;
  h << 40, 6, -2, 35;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  for (auto [p, q] : {std::pair{1, 1}, {1, -2}, {3, 2}}) {
    const Direction d = make_direction(h, p, q);
    EXPECT_NEAR(d.normal.dot(d.a), 0, 1e-9);
    EXPECT_NEAR(d.period, std::abs(h.determinant()) / d.a.norm(), 1e-9);
    for (int k = 0; k < 20; ++k) {
      const Vec2 s(U(rng), U(rng));
      const double phi = d.phi(s);
      auto same = [&](double a) { double x = std::abs(a - phi); return std::min(x, 1 - x) < 1e-9; };
      EXPECT_TRUE(same(d.phi(s + Vec2(1, 0))));
      EXPECT_TRUE(same(d.phi(s + Vec2(-2, 3))));
      EXPECT_TRUE(same(d.phi(s + 0.37 * Vec2(p, q))));  // along the band
      // w = phi * period is the distance along the real normal (mod period).
      const double w = d.normal.dot(h * s);
      double r = std::fmod(w - phi * d.period, d.period);
      if (r < 0) r += d.period;
      EXPECT_LT(std::min(r, d.period - r), 1e-8);
    }
  }
}

}  // namespace
}  // namespace analysis
