// The reported measures on constructed input: peak, residual and onset of a loading
// curve of known shape, and the void ratio of a state with overlapping disks.
#include <gtest/gtest.h>

#include <Kokkos_Core.hpp>
#include <cmath>
#include <vector>

#include "measures.hpp"

namespace {

// q rises linearly to 3 at eps 1 %, falls linearly to 1 at eps 4 %, then grows with
// slope 5 (per unit strain) to the end at 8 %; rows every 0.05 %.
constexpr double kStep = 5e-4, kPeakEps = 0.01, kPeak = 3, kEndDrop = 0.04, kRes = 1, kSlope = 5, kEnd = 0.08;
double q_of(double e) {
  if (e <= kPeakEps) return kPeak * e / kPeakEps;
  if (e <= kEndDrop) return kPeak + (kRes - kPeak) * (e - kPeakEps) / (kEndDrop - kPeakEps);
  return kRes + kSlope * (e - kEndDrop);
}
std::vector<protocol::CurvePoint> curve() {
  std::vector<protocol::CurvePoint> c;
  for (int k = 0; k * kStep <= kEnd + 1e-12; ++k) c.push_back({k * kStep, q_of(k * kStep)});
  return c;
}

TEST(CurveMeasures, PeakResidualAndOnsetOfAKnownCurve) {
  const auto c = curve();
  const protocol::CurveMeasures m = protocol::curve_measures(c);
  EXPECT_DOUBLE_EQ(m.peak_q, kPeak);
  EXPECT_NEAR(m.peak_eps11, kPeakEps, 1e-12);
  // Residual: the mean over eps >= 6 % of a line, its value at the middle, 7 %
  // (rows 6 % to 8 % inclusive are symmetric about it).
  EXPECT_NEAR(m.residual_q, kRes + kSlope * (0.07 - kEndDrop), 1e-9);
  // Onset: the 0.5 % window mean of a line is its centre value, so the first row with
  // q - q_res <= 0.1 (q_peak - q_res) on the falling branch, rounded up to the row grid.
  const double qr = m.residual_q, target = qr + 0.1 * (kPeak - qr);
  const double e_onset = kPeakEps + (kPeak - target) / (kPeak - kRes) * (kEndDrop - kPeakEps);
  EXPECT_GE(m.onset_eps11, e_onset - 1e-12);
  EXPECT_LT(m.onset_eps11, e_onset + kStep);
}

TEST(CurveMeasures, FirstOfEqualPeaksAndNoDrop) {
  std::vector<protocol::CurvePoint> c{{0, 0}, {0.001, 2}, {0.002, 1}, {0.003, 2}, {0.004, 1.5}};
  const auto m = protocol::curve_measures(c);
  EXPECT_EQ(m.peak_eps11, 0.001);
  // A curve still rising at its end: no residual state, onset at the end.
  std::vector<protocol::CurvePoint> up;
  for (int k = 0; k <= 20; ++k) up.push_back({k * 1e-3, double(k)});
  EXPECT_EQ(protocol::curve_measures(up).onset_eps11, 0.02);
  EXPECT_EQ(protocol::curve_measures({}).peak_q, 0);
}

// Three disks, two of them overlapping by half a radius: the solid area is the sum of
// the disks' areas (each counted whole; e = (A - A_s) / A_s, SPEC.md), not the area of
// their union.
TEST(VoidRatio, SolidAreaCountsOverlapsInEachDisk) {
  dem::Particles p(3);
  auto r = Kokkos::create_mirror_view(p.radius);
  r(0) = 0.5; r(1) = 0.5; r(2) = 0.3;
  Kokkos::deep_copy(p.radius, r);
  const double as = M_PI * (0.25 + 0.25 + 0.09);
  EXPECT_NEAR(protocol::solid_area(p), as, 1e-15);
  const double area = 4.0;
  EXPECT_NEAR(protocol::void_ratio(area, protocol::solid_area(p)), (area - as) / as, 1e-15);
  p.material.rho = 2;
  EXPECT_NEAR(protocol::total_mass(p), 2 * as, 1e-14);
}

}  // namespace
