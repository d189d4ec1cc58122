// Sample generation (protocol/sample) against the laws it draws from and brute-force
// geometry, and the size-table CSV reader (app/format/size_table). Host-only, no Kokkos.
//
// The generator scales all drawn sizes by one factor s so that the mean diameter is exact;
// s depends on the draws. For a law on [lo, hi] with nonzero density at both ends, s lies in
// [max d / hi, min d / lo], an interval O(1/n) wide, so its midpoint recovers the unscaled
// draws far more precisely than the O(1/sqrt n) statistical bounds below.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "sample.hpp"
#include "size_table.hpp"

namespace {

using protocol::Sample;
using protocol::SampleSpec;
using Kind = protocol::SizeDistribution::Kind;
using Placement = SampleSpec::Placement;

SampleSpec spec_of(Kind kind, int n, uint64_t seed = 1) {
  SampleSpec sp;
  sp.n = n;
  sp.seed = seed;
  sp.sizes.kind = kind;
  if (kind == Kind::Table) {
    sp.sizes.table_d = {1, 1.5, 2, 2.5, 3};
    sp.sizes.table_cum = {0, 0.2, 0.2, 0.7, 1};  // nothing in (1.5, 2)
  }
  return sp;
}

std::vector<double> diameters(const Sample& s) {
  std::vector<double> d(s.radius.size());
  for (size_t i = 0; i < d.size(); ++i) d[i] = 2 * s.radius[i];
  return d;
}

double mean(const std::vector<double>& x) { return std::accumulate(x.begin(), x.end(), 0.0) / double(x.size()); }

// Central moment k about the sample mean.
double moment(const std::vector<double>& x, int k) {
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += std::pow(v - m, k);
  return s / double(x.size());
}

// The scale factor from the support [lo, hi] of the unscaled law (see the top).
double recovered_scale(const std::vector<double>& x, double lo, double hi) {
  const double s_lo = *std::max_element(x.begin(), x.end()) / hi;
  const double s_hi = *std::min_element(x.begin(), x.end()) / lo;
  EXPECT_LE(s_lo, s_hi * (1 + 1e-12)) << "sizes outside the law's support";
  EXPECT_LT(s_hi / s_lo - 1, 2e-3) << "support not filled";
  return 0.5 * (s_lo + s_hi);
}

std::vector<double> divided(std::vector<double> x, double s) {
  for (double& v : x) v /= s;
  return x;
}

// Kolmogorov-Smirnov distance between the empirical CDF of x and F.
double ks_distance(std::vector<double> x, const std::function<double(double)>& F) {
  std::sort(x.begin(), x.end());
  const double n = double(x.size());
  double D = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double f = F(x[i]);
    D = std::max({D, f - double(i) / n, double(i + 1) / n - f});
  }
  return D;
}

// Piecewise-linear interpolation of y against x, 0 below and 1 above.
double piecewise_linear(const std::vector<double>& x, const std::vector<double>& y, double v) {
  if (v <= x.front()) return 0;
  if (v >= x.back()) return 1;
  const size_t k = size_t(std::upper_bound(x.begin(), x.end(), v) - x.begin()) - 1;
  return y[k] + (y[k + 1] - y[k]) * (v - x[k]) / (x[k + 1] - x[k]);
}

const std::vector<Kind> kAllKinds = {Kind::UniformRadius, Kind::UniformArea, Kind::Bidisperse, Kind::Lognormal,
                                     Kind::Table};

}  // namespace

TEST(Sample, MeanDiameterIsExactForEveryKind) {
  for (Kind kind : kAllKinds)
    for (Placement pl : {Placement::Grid, Placement::Random}) {
      SampleSpec sp = spec_of(kind, 2000, 5);
      sp.mean_diameter = 0.37;
      sp.placement = pl;
      const auto d = diameters(protocol::generate_sample(sp));
      EXPECT_NEAR(mean(d) / sp.mean_diameter, 1, 1e-12) << int(kind) << " " << int(pl);
    }
}

// The app's generator before protocol/sample (app/run.cpp, Runner::generate), operation for
// operation: UniformRadius on the grid must keep its bits, so that old scenes give old runs.
TEST(Sample, UniformRadiusGridKeepsTheAppGeneratorBits) {
  struct Case { int n; double r_ratio; uint64_t seed; double mean_diameter, grid_spacing; };
  for (const Case c : {Case{2500, 5.0 / 3.0, 1, 1.0, 1.1}, Case{1000, 1.2, 77, 0.013, 1.5}}) {
    const int n = c.n;
    const double rmin = 1.0 / (1.0 + c.r_ratio), rmax = c.r_ratio / (1.0 + c.r_ratio);
    const int nx = int(std::ceil(std::sqrt(double(n)))), ny = (n + nx - 1) / nx;
    std::mt19937_64 rng(uint64_t(c.seed));
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<double> r(static_cast<size_t>(n));
    double dsum = 0;
    for (auto& x : r) { x = rmin + (rmax - rmin) * U(rng); dsum += 2 * x; }
    const double scale = n / dsum * c.mean_diameter;
    for (auto& x : r) x *= scale;
    const double pitch = c.grid_spacing * 2 * rmax * scale;

    SampleSpec sp = spec_of(Kind::UniformRadius, n, c.seed);
    sp.sizes.r_ratio = c.r_ratio;
    sp.mean_diameter = c.mean_diameter;
    sp.grid_spacing = c.grid_spacing;
    const Sample s = protocol::generate_sample(sp);
    ASSERT_EQ(s.radius.size(), size_t(n));
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(s.radius[size_t(i)], r[size_t(i)]) << i;
      ASSERT_EQ(s.sx[size_t(i)], (i % nx + 0.5) / nx) << i;
      ASSERT_EQ(s.sy[size_t(i)], (i / nx + 0.5) / ny) << i;
    }
    EXPECT_EQ(s.h[0], nx * pitch);
    EXPECT_EQ(s.h[1], 0);
    EXPECT_EQ(s.h[2], 0);
    EXPECT_EQ(s.h[3], ny * pitch);
  }
}

// The paper's layout: row-major on an nx x ny grid of cells of the pitch, nx = ceil(sqrt n).
TEST(Sample, GridLayoutIsTheCentresOfAnNxByNyGrid) {
  for (Kind kind : {Kind::UniformRadius, Kind::Bidisperse, Kind::Lognormal}) {
    SampleSpec sp = spec_of(kind, 600, 3);  // nx = 25, ny = 24, the last row full
    sp.grid_spacing = 1.25;
    const Sample s = protocol::generate_sample(sp);
    const int nx = 25, ny = 24;
    for (int i = 0; i < sp.n; ++i) {
      const int col = i % nx, row = i / nx;
      EXPECT_NEAR(s.sx[size_t(i)], (col + 0.5) / nx, 1e-15);
      EXPECT_NEAR(s.sy[size_t(i)], (row + 0.5) / ny, 1e-15);
    }
    EXPECT_EQ(s.h[1], 0);
    EXPECT_EQ(s.h[2], 0);
    const double pitch = s.h[0] / nx;
    EXPECT_NEAR(s.h[3] / ny / pitch, 1, 1e-15);
    const auto d = diameters(s);
    const double dmax = *std::max_element(d.begin(), d.end());
    if (kind == Kind::UniformRadius) {
      // The law's largest diameter, 2 r_max s (the app's choice), at least the largest drawn.
      const double rmax = sp.sizes.r_ratio / (1 + sp.sizes.r_ratio);
      const double scale = recovered_scale(d, 2 / (1 + sp.sizes.r_ratio), 2 * rmax);
      EXPECT_NEAR(pitch / (sp.grid_spacing * 2 * rmax * scale), 1, 1e-3);
      EXPECT_GE(pitch, sp.grid_spacing * dmax * (1 - 1e-15));
    } else {
      EXPECT_NEAR(pitch / (sp.grid_spacing * dmax), 1, 1e-15);
    }
  }
}

TEST(Sample, UniformRadiusFollowsTheUniformLaw) {
  SampleSpec sp = spec_of(Kind::UniformRadius, 20000, 11);
  sp.sizes.r_ratio = 2;
  const int n = sp.n;
  const double rmin = 1.0 / 3, rmax = 2.0 / 3, w = rmax - rmin;
  const auto r0 = protocol::generate_sample(sp).radius;
  const auto r = divided(r0, recovered_scale(r0, rmin, rmax));
  const double se_mean = w / std::sqrt(12.0 * n), se_var = w * w / std::sqrt(180.0 * n);
  const double m = mean(r), var = moment(r, 2);
  EXPECT_LT(std::abs(m - 0.5 * (rmin + rmax)), 4 * se_mean);
  EXPECT_LT(std::abs(var - w * w / 12), 4 * se_var);
  std::printf("uniform radius: mean %.3f se, variance %.3f se\n", (m - 0.5) / se_mean, (var - w * w / 12) / se_var);
}

TEST(Sample, UniformAreaFollowsTheUniformLawOfRSquared) {
  SampleSpec sp = spec_of(Kind::UniformArea, 20000, 12);
  sp.sizes.r_ratio = 3;
  const int n = sp.n;
  const double rmin = 0.25, rmax = 0.75;
  const auto r0 = protocol::generate_sample(sp).radius;
  const auto r = divided(r0, recovered_scale(r0, rmin, rmax));
  std::vector<double> a(r.size());
  for (size_t i = 0; i < r.size(); ++i) a[i] = r[i] * r[i];
  const double w = rmax * rmax - rmin * rmin, se = w / std::sqrt(12.0 * n);
  const double m = mean(a), expect = 0.5 * (rmin * rmin + rmax * rmax);
  EXPECT_LT(std::abs(m - expect), 4 * se);
  EXPECT_LT(std::abs(moment(a, 2) - w * w / 12), 4 * w * w / std::sqrt(180.0 * n));
  std::printf("uniform area: mean r^2 %.3f se\n", (m - expect) / se);
}

TEST(Sample, BidisperseHasTwoSizesInTheirRatioAndFraction) {
  SampleSpec sp = spec_of(Kind::Bidisperse, 20000, 13);
  sp.sizes.size_ratio = 1.4;
  sp.sizes.large_fraction = 0.3;
  const auto d = diameters(protocol::generate_sample(sp));
  const std::set<double> sizes(d.begin(), d.end());
  ASSERT_EQ(sizes.size(), 2u);
  EXPECT_NEAR(*sizes.rbegin() / *sizes.begin(), 1.4, 1e-15);
  const double large = double(std::count(d.begin(), d.end(), *sizes.rbegin())) / double(d.size());
  const double se = std::sqrt(0.3 * 0.7 / double(d.size()));
  EXPECT_LT(std::abs(large - 0.3), 4 * se);
  std::printf("bidisperse: large fraction %.3f se\n", (large - 0.3) / se);
}

// Untruncated in practice (max_ratio 1e6: 23 sigma either side). The mean diameter is fixed,
// so E ln(d / mean_diameter) = E ln X - ln E X = -sigma^2 / 2 for X = exp(N(0, sigma^2)),
// with a standard error sqrt((e^{sigma^2} - 1 - sigma^2) / n) (delta method).
TEST(Sample, LognormalHasTheMeanAndStdOfLnD) {
  SampleSpec sp = spec_of(Kind::Lognormal, 20000, 14);
  const double sig = 0.3;
  sp.sizes.sigma_ln = sig;
  sp.sizes.max_ratio = 1e6;
  sp.mean_diameter = 2.5;
  const int n = sp.n;
  std::vector<double> ln = diameters(protocol::generate_sample(sp));
  for (double& x : ln) x = std::log(x / sp.mean_diameter);
  const double se_mean = std::sqrt((std::exp(sig * sig) - 1 - sig * sig) / n), se_sd = sig / std::sqrt(2.0 * n);
  const double m = mean(ln), sd = std::sqrt(moment(ln, 2));
  EXPECT_LT(std::abs(m + 0.5 * sig * sig), 4 * se_mean);
  EXPECT_LT(std::abs(sd - sig), 4 * se_sd);
  std::printf("lognormal: mean ln d %.3f se, std ln d %.3f se\n", (m + 0.5 * sig * sig) / se_mean, (sd - sig) / se_sd);
}

// The truncation to d_max / d_min <= max_ratio, in both of the sampler's regimes (window
// wider and narrower than sigma), and the truncated normal's standard deviation
// sigma^2 (1 - 2 alpha phi(alpha) / erf(alpha / sqrt 2)), alpha = a / sigma, a = ln(max_ratio) / 2.
TEST(Sample, LognormalTruncationIsRespected) {
  struct Case { double sigma, max_ratio; };
  for (const Case c : {Case{0.25, 4}, Case{0.5, 2}}) {
    SampleSpec sp = spec_of(Kind::Lognormal, 20000, 15);
    sp.sizes.sigma_ln = c.sigma;
    sp.sizes.max_ratio = c.max_ratio;
    std::vector<double> ln = diameters(protocol::generate_sample(sp));
    for (double& x : ln) x = std::log(x);
    const double range = *std::max_element(ln.begin(), ln.end()) - *std::min_element(ln.begin(), ln.end());
    const double a = 0.5 * std::log(c.max_ratio);
    EXPECT_LE(range, 2 * a + 1e-12);
    EXPECT_GT(range, 0.995 * 2 * a);  // the density is nonzero up to the cut
    const double alpha = a / c.sigma, phi = std::exp(-0.5 * alpha * alpha) / std::sqrt(2 * M_PI);
    const double sd_law = c.sigma * std::sqrt(1 - 2 * alpha * phi / std::erf(alpha / std::sqrt(2.0)));
    const double m2 = moment(ln, 2), sd = std::sqrt(m2);
    const double se = std::sqrt((moment(ln, 4) - m2 * m2) / double(ln.size())) / (2 * sd);
    EXPECT_LT(std::abs(sd - sd_law), 4 * se) << c.sigma;
    std::printf("lognormal sigma %g max_ratio %g: range/2a %.5f, std ln d %.3f se\n", c.sigma, c.max_ratio,
                range / (2 * a), (sd - sd_law) / se);
  }
}

TEST(Sample, TableByNumberMatchesItsCdf) {
  SampleSpec sp = spec_of(Kind::Table, 20000, 16);
  sp.mean_diameter = 0.8;
  const auto& t = sp.sizes;
  const auto d0 = diameters(protocol::generate_sample(sp));
  const auto d = divided(d0, recovered_scale(d0, t.table_d.front(), t.table_d.back()));
  const double D = ks_distance(d, [&](double x) { return piecewise_linear(t.table_d, t.table_cum, x); });
  const double crit = 1.63 / std::sqrt(double(d.size()));
  EXPECT_LT(D, crit);
  EXPECT_EQ(std::count_if(d.begin(), d.end(), [](double x) { return x > 1.5 * (1 + 1e-3) && x < 2 * (1 - 1e-3); }), 0);
  std::printf("table by number: KS %.5f (1 %% critical %.5f)\n", D, crit);
}

// A table by mass (area, d^2). Its mass CDF: a weighted empirical CDF does not follow
// Kolmogorov's law (scaled by sqrt(n_eff), n_eff = (sum w)^2 / sum w^2, its 99 % point was
// 1.9 over 400 seeds of a similar table, not 1.63), so the disks are thinned instead, each kept with probability
// (d / d_max)^2 by the test's own generator: the kept ones are an unweighted sample of the
// mass law, and the usual critical value holds at their count. The number CDF is checked
// as well, against the table's mass density divided by d^2, integrated numerically
// (midpoint rule).
TEST(Sample, TableByMassMatchesItsMassCdf) {
  SampleSpec sp = spec_of(Kind::Table, 100000, 17);
  sp.sizes.table_d = {0.5, 1, 1.5, 4};  // unequal bin size ratios: weights from bin mids would show
  sp.sizes.table_cum = {0, 0.1, 0.5, 1};
  sp.sizes.table_by_mass = true;
  const auto& t = sp.sizes;
  const double d_max = t.table_d.back();
  const auto d0 = diameters(protocol::generate_sample(sp));
  const auto d = divided(d0, recovered_scale(d0, t.table_d.front(), d_max));
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<double> by_mass;
  for (double x : d)
    if (U(rng) < (x / d_max) * (x / d_max)) by_mass.push_back(x);
  const double Dm = ks_distance(by_mass, [&](double x) { return piecewise_linear(t.table_d, t.table_cum, x); });
  const double crit_m = 1.63 / std::sqrt(double(by_mass.size()));
  EXPECT_LT(Dm, crit_m);

  const auto number_density_integral = [&](double x) {  // int_{d_0}^{x} m(d) / d^2 dd
    double s = 0;
    for (size_t k = 0; k + 1 < t.table_d.size(); ++k) {
      const double a = t.table_d[k], b = std::min(x, t.table_d[k + 1]);
      if (b <= a) break;
      const double m = (t.table_cum[k + 1] - t.table_cum[k]) / (t.table_d[k + 1] - a);
      const int steps = 200;
      const double h = (b - a) / steps;
      for (int j = 0; j < steps; ++j) {
        const double y = a + (j + 0.5) * h;
        s += m * h / (y * y);
      }
    }
    return s;
  };
  const double total = number_density_integral(d_max);
  const double Dn = ks_distance(d, [&](double x) { return number_density_integral(x) / total; });
  const double crit_n = 1.63 / std::sqrt(double(d.size()));
  EXPECT_LT(Dn, crit_n);
  std::printf("table by mass: mass KS %.5f over %zu kept disks (1 %% critical %.5f), number KS %.5f (%.5f)\n", Dm,
              by_mass.size(), crit_m, Dn, crit_n);
}

// Brute force over all pairs, periodic minimum image.
TEST(Sample, RandomPlacementHasNoOverlapAndTheSolidFraction) {
  struct Case { Kind kind; double phi; };
  for (const Case c : {Case{Kind::UniformRadius, 0.45}, Case{Kind::Bidisperse, 0.5}, Case{Kind::Lognormal, 0.5},
                       Case{Kind::Table, 0.5}}) {
    SampleSpec sp = spec_of(c.kind, 3000, 18);
    sp.sizes.max_ratio = 10;
    sp.sizes.sigma_ln = 0.5;
    sp.mean_diameter = 1.7;
    sp.placement = Placement::Random;
    sp.solid_fraction = c.phi;
    const Sample s = protocol::generate_sample(sp);
    const int n = sp.n;
    ASSERT_EQ(s.h[1], 0);
    ASSERT_EQ(s.h[2], 0);
    const double L = s.h[0];
    ASSERT_EQ(s.h[3], L);
    double area = 0, worst = 1e300;
    for (int i = 0; i < n; ++i) {
      area += M_PI * s.radius[size_t(i)] * s.radius[size_t(i)];
      ASSERT_TRUE(s.sx[size_t(i)] >= 0 && s.sx[size_t(i)] < 1 && s.sy[size_t(i)] >= 0 && s.sy[size_t(i)] < 1);
      for (int j = 0; j < i; ++j) {
        double dx = s.sx[size_t(i)] - s.sx[size_t(j)], dy = s.sy[size_t(i)] - s.sy[size_t(j)];
        dx = (dx - std::round(dx)) * L, dy = (dy - std::round(dy)) * L;
        worst = std::min(worst, std::hypot(dx, dy) / (s.radius[size_t(i)] + s.radius[size_t(j)]));
      }
    }
    EXPECT_GE(worst, 1) << int(c.kind);
    EXPECT_NEAR(area / (L * L) / c.phi, 1, 1e-12);
    // Sizes in drawing order: the same as the grid's from the same seed (sizes are drawn first).
    SampleSpec grid = sp;
    grid.placement = Placement::Grid;
    EXPECT_EQ(s.radius, protocol::generate_sample(grid).radius);
    std::printf("random %d at %.2f: smallest distance / (r_i + r_j) %.6f\n", int(c.kind), c.phi, worst);
  }
}

// n = 1e5: the bin grid keeps it fast; no overlap checked by a sweep along x (sorted, each
// disk against those less than one largest diameter ahead, wrapping around).
TEST(Sample, RandomPlacementOfAHundredThousandDisks) {
  SampleSpec sp = spec_of(Kind::UniformRadius, 100000, 19);
  sp.placement = Placement::Random;
  sp.solid_fraction = 0.45;
  const Sample s = protocol::generate_sample(sp);
  const double L = s.h[0];
  const double dmax = 2 * *std::max_element(s.radius.begin(), s.radius.end());
  std::vector<int> by_x(s.radius.size());
  std::iota(by_x.begin(), by_x.end(), 0);
  std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return s.sx[size_t(a)] < s.sx[size_t(b)]; });
  const size_t n = by_x.size();
  long overlaps = 0;
  for (size_t a = 0; a < n; ++a) {
    const size_t i = size_t(by_x[a]);
    for (size_t k = 1; k < n; ++k) {
      const size_t j = size_t(by_x[(a + k) % n]);
      double dx = s.sx[j] - s.sx[i];
      dx -= std::floor(dx);  // ahead, through the boundary
      if (dx * L >= dmax) break;
      double dy = s.sy[j] - s.sy[i];
      dy -= std::round(dy);
      const double c = s.radius[i] + s.radius[j];
      overlaps += (dx * L) * (dx * L) + (dy * L) * (dy * L) < c * c;
    }
  }
  EXPECT_EQ(overlaps, 0);
  double area = 0;
  for (double r : s.radius) area += M_PI * r * r;
  EXPECT_NEAR(area / (L * L) / sp.solid_fraction, 1, 1e-12);
}

// Monodisperse random sequential addition jams near 0.547: 0.6 cannot be reached.
TEST(Sample, RandomPlacementRefusesAFractionItCannotReach) {
  SampleSpec sp = spec_of(Kind::UniformRadius, 500, 20);
  sp.sizes.r_ratio = 1;
  sp.placement = Placement::Random;
  sp.solid_fraction = 0.6;
  try {
    protocol::generate_sample(sp);
    FAIL() << "no refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("solid_fraction: random placement found no free spot for disk ", 0), 0u)
        << e.what();
    std::printf("%s\n", e.what());
  }
}

TEST(Sample, InvalidSpecsNameTheField) {
  struct Case { const char* field; std::function<void(SampleSpec&)> set; };
  const auto table = [](std::vector<double> d, std::vector<double> c) {
    return [d, c](SampleSpec& s) { s.sizes.kind = Kind::Table, s.sizes.table_d = d, s.sizes.table_cum = c; };
  };
  const auto random = [](double phi) {
    return [phi](SampleSpec& s) { s.placement = Placement::Random, s.solid_fraction = phi; };
  };
  const std::vector<Case> cases = {
      {"n", [](SampleSpec& s) { s.n = 1; }},
      {"n", [](SampleSpec& s) { s.n = 4; }},  // a cell narrower than two diameters
      {"n", [](SampleSpec& s) { s.n = 16, s.skin = 10; }},
      {"n", [](SampleSpec& s) { s.n = 4, s.placement = Placement::Random; }},
      {"mean_diameter", [](SampleSpec& s) { s.mean_diameter = 0; }},
      {"mean_diameter", [](SampleSpec& s) { s.mean_diameter = NAN; }},
      {"skin", [](SampleSpec& s) { s.skin = -0.1; }},
      {"r_ratio", [](SampleSpec& s) { s.sizes.r_ratio = 0.5; }},
      {"r_ratio", [](SampleSpec& s) { s.sizes.kind = Kind::UniformArea, s.sizes.r_ratio = NAN; }},
      {"size_ratio", [](SampleSpec& s) { s.sizes.kind = Kind::Bidisperse, s.sizes.size_ratio = 0.9; }},
      {"large_fraction", [](SampleSpec& s) { s.sizes.kind = Kind::Bidisperse, s.sizes.large_fraction = -0.1; }},
      {"large_fraction", [](SampleSpec& s) { s.sizes.kind = Kind::Bidisperse, s.sizes.large_fraction = 1.1; }},
      {"sigma_ln", [](SampleSpec& s) { s.sizes.kind = Kind::Lognormal, s.sizes.sigma_ln = 0; }},
      {"max_ratio", [](SampleSpec& s) { s.sizes.kind = Kind::Lognormal, s.sizes.max_ratio = 1; }},
      {"table", table({1}, {0})},
      {"table", table({1, 2}, {0, 0.5, 1})},
      {"table", table({1, 2, 2}, {0, 0.5, 1})},
      {"table", table({0, 1, 2}, {0, 0.5, 1})},
      {"table", table({1, 2, 3}, {0.1, 0.5, 1})},
      {"table", table({1, 2, 3}, {0, 0.5, 0.9})},
      {"table", table({1, 2, 3, 4}, {0, 0.6, 0.5, 1})},
      {"grid_spacing", [](SampleSpec& s) { s.grid_spacing = 0.99; }},
      {"solid_fraction", random(0)},
      {"solid_fraction", random(0.61)},
  };
  for (const Case& c : cases) {
    SampleSpec sp = spec_of(Kind::UniformRadius, 100);
    c.set(sp);
    try {
      protocol::generate_sample(sp);
      ADD_FAILURE() << c.field << ": no refusal";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(std::string(c.field) + ": ", 0), 0u) << e.what();
    }
  }
  SampleSpec sp = spec_of(Kind::UniformRadius, 100);
  sp.sizes.r_ratio = 0.5;
  try {
    protocol::generate_sample(sp);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "r_ratio: must be >= 1, got 0.5");
  }
  sp = spec_of(Kind::Table, 100);
  sp.sizes.table_d = {1, 2, 2};
  sp.sizes.table_cum = {0, 0.5, 1};
  try {
    protocol::generate_sample(sp);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "table: diameters must increase (row 3)");
  }
}

TEST(Sample, SameSeedSameSampleAnotherSeedAnother) {
  for (Kind kind : kAllKinds)
    for (Placement pl : {Placement::Grid, Placement::Random}) {
      SampleSpec sp = spec_of(kind, 500, 21);
      sp.placement = pl;
      const Sample a = protocol::generate_sample(sp), b = protocol::generate_sample(sp);
      EXPECT_EQ(a.radius, b.radius);
      EXPECT_EQ(a.sx, b.sx);
      EXPECT_EQ(a.sy, b.sy);
      EXPECT_TRUE(std::equal(a.h, a.h + 4, b.h));
      sp.seed = 22;
      const Sample c = protocol::generate_sample(sp);
      EXPECT_NE(a.radius, c.radius) << int(kind);
      if (pl == Placement::Random) {
        EXPECT_NE(a.sx, c.sx);
      }
    }
}

namespace {

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "dem_size_table_" + name + ".csv";
  std::ofstream(path) << text;
  return path;
}

void expect_error(const std::string& path, const std::string& tail) {
  try {
    app::read_size_table(path);
    ADD_FAILURE() << path << ": no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + tail);
  }
}

}  // namespace

TEST(SizeTable, ReadsColumnsByNameSkippingComments) {
  const auto path = write_file("good", "# sieve analysis\n\ncumulative, sieve, diameter\r\n0,a,0.1\n# mid\n"
                                       "0.25,b,0.2\r\n1,c,4e-1\n");
  const app::SizeTable t = app::read_size_table(path);
  EXPECT_EQ(t.d, (std::vector<double>{0.1, 0.2, 0.4}));
  EXPECT_EQ(t.cum, (std::vector<double>{0, 0.25, 1}));
}

TEST(SizeTable, ErrorsNameFileAndLine) {
  expect_error(::testing::TempDir() + "dem_size_table_absent.csv", ": cannot open");
  expect_error(write_file("nocol", "# c\ndiameter,cum\n1,0\n2,1\n"),
               ":2: no column named 'cumulative' in the header");
  expect_error(write_file("nan", "diameter,cumulative\n1,0\n2,x\n3,1\n"), ":3: cumulative: not a number: 'x'");
  expect_error(write_file("trail", "diameter,cumulative\n1,0\n2.5mm,1\n"), ":3: diameter: not a number: '2.5mm'");
  expect_error(write_file("short", "diameter,cumulative,note\n1,0,a\n2,1\n"), ":3: 2 fields, the header has 3");
  expect_error(write_file("rows", "diameter,cumulative\n1,0\n# end\n"), ":3: 1 rows, need at least 2");
  expect_error(write_file("empty", ""), ":1: no header line (with columns 'diameter' and 'cumulative')");
}
