#include "sample.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

namespace protocol {

namespace {

using Kind = SizeDistribution::Kind;

std::string str(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

[[noreturn]] void refuse(const std::string& field, const std::string& why) {
  throw std::invalid_argument(field + ": " + why);
}

// Written as !(x ok) so that NaN is refused too.
void require(bool ok, const char* field, const char* rule, double got) {
  if (!ok) refuse(field, std::string("must be ") + rule + ", got " + str(got));
}

void check_table(const SizeDistribution& s) {
  const auto& d = s.table_d;
  const auto& c = s.table_cum;
  if (d.size() != c.size())
    refuse("table", std::to_string(d.size()) + " diameters but " + std::to_string(c.size()) + " cumulative fractions");
  if (d.size() < 2) refuse("table", "needs at least 2 rows, got " + std::to_string(d.size()));
  const auto row = [](size_t k) { return " (row " + std::to_string(k + 1) + ")"; };
  for (size_t k = 0; k < d.size(); ++k) {
    if (!(d[k] > 0) || !std::isfinite(d[k])) refuse("table", "diameters must be > 0" + row(k));
    if (k > 0 && !(d[k] > d[k - 1])) refuse("table", "diameters must increase" + row(k));
    if (!(c[k] >= 0 && c[k] <= 1)) refuse("table", "cumulative fractions must lie in [0, 1]" + row(k));
    if (k > 0 && c[k] < c[k - 1]) refuse("table", "cumulative fractions must not decrease" + row(k));
  }
  if (c.front() != 0) refuse("table", "the cumulative fraction must start at 0" + row(0));
  if (c.back() != 1) refuse("table", "the cumulative fraction must end at 1" + row(c.size() - 1));
}

// Only the fields that the chosen kind and placement use are checked.
void validate(const SampleSpec& sp) {
  require(sp.n >= 2, "n", ">= 2", sp.n);
  require(sp.mean_diameter > 0 && std::isfinite(sp.mean_diameter), "mean_diameter", "> 0", sp.mean_diameter);
  require(sp.skin >= 0 && std::isfinite(sp.skin), "skin", ">= 0", sp.skin);
  const SizeDistribution& s = sp.sizes;
  switch (s.kind) {
    case Kind::UniformRadius:
    case Kind::UniformArea:
      require(s.r_ratio >= 1 && std::isfinite(s.r_ratio), "r_ratio", ">= 1", s.r_ratio);
      break;
    case Kind::Bidisperse:
      require(s.size_ratio >= 1 && std::isfinite(s.size_ratio), "size_ratio", ">= 1", s.size_ratio);
      require(s.large_fraction >= 0 && s.large_fraction <= 1, "large_fraction", "in [0, 1]", s.large_fraction);
      break;
    case Kind::Lognormal:
      require(s.sigma_ln > 0 && std::isfinite(s.sigma_ln), "sigma_ln", "> 0", s.sigma_ln);
      require(s.max_ratio > 1, "max_ratio", "> 1", s.max_ratio);  // infinity: not truncated
      break;
    case Kind::Table: check_table(s); break;
  }
  if (sp.placement == SampleSpec::Placement::Grid)
    require(sp.grid_spacing >= 1 && std::isfinite(sp.grid_spacing), "grid_spacing", ">= 1", sp.grid_spacing);
  else
    require(sp.solid_fraction > 0 && sp.solid_fraction <= 0.6, "solid_fraction", "in (0, 0.6]", sp.solid_fraction);
}

// Diameter sampler for a piecewise-linear cumulative distribution: by number, d is linear in
// the cumulative fraction within a bin. By mass (area, d^2 in 2D), the mass density is
// constant within a bin, so the number density there is proportional to 1 / d^2: integrated
// exactly, bin k holds a number dM_k / (d_k d_{k+1}), and within it 1 / d is linear in the
// number fraction. Both are exact inverse CDFs.
struct TableSampler {
  const std::vector<double>& d;
  std::vector<double> cum;  // by number
  bool by_mass;

  explicit TableSampler(const SizeDistribution& s) : d(s.table_d), cum(s.table_cum), by_mass(s.table_by_mass) {
    if (!by_mass) return;
    cum[0] = 0;
    for (size_t k = 1; k < d.size(); ++k)
      cum[k] = cum[k - 1] + (s.table_cum[k] - s.table_cum[k - 1]) / (d[k - 1] * d[k]);
    const double total = cum.back();
    for (double& x : cum) x /= total;
  }

  double operator()(double u) const {  // u in [0, 1)
    const size_t k = size_t(std::upper_bound(cum.begin(), cum.end(), u) - cum.begin()) - 1;
    const double t = (u - cum[k]) / (cum[k + 1] - cum[k]);
    if (!by_mass) return d[k] + (d[k + 1] - d[k]) * t;
    return 1 / (1 / d[k] - (1 / d[k] - 1 / d[k + 1]) * t);
  }
};

// The radii before scaling, in drawing order. UniformRadius draws exactly as the app's
// generator always did (one U per disk), so that its samples keep their bits.
std::vector<double> draw_radii(const SampleSpec& sp, std::mt19937_64& rng, double rmin, double rmax) {
  const SizeDistribution& s = sp.sizes;
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<double> r(static_cast<size_t>(sp.n));
  switch (s.kind) {
    case Kind::UniformRadius:
      for (auto& x : r) x = rmin + (rmax - rmin) * U(rng);
      break;
    case Kind::UniformArea:
      for (auto& x : r) x = std::sqrt(rmin * rmin + (rmax * rmax - rmin * rmin) * U(rng));
      break;
    case Kind::Bidisperse:
      for (auto& x : r) x = U(rng) < s.large_fraction ? 0.5 * s.size_ratio : 0.5;
      break;
    case Kind::Lognormal: {
      // ln d ~ N(0, sigma_ln) truncated to |ln d| <= a (d_max / d_min <= max_ratio), by
      // rejection: proposals from the normal when the window is wider than sigma_ln
      // (acceptance >= 68 %), else uniform on the window, accepted with probability
      // exp(-z^2 / 2 sigma^2) (>= 61 %), so that a narrow window cannot stall.
      const double sig = s.sigma_ln, a = 0.5 * std::log(s.max_ratio);
      std::normal_distribution<double> N(0, sig);
      for (auto& x : r) {
        double z;
        if (a >= sig) {
          do z = N(rng); while (std::abs(z) > a);
        } else {
          do z = a * (2 * U(rng) - 1); while (U(rng) >= std::exp(-0.5 * z * z / (sig * sig)));
        }
        x = 0.5 * std::exp(z);
      }
      break;
    }
    case Kind::Table: {
      const TableSampler draw(s);
      for (auto& x : r) x = 0.5 * draw(U(rng));
      break;
    }
  }
  return r;
}

// Random sequential addition, largest disk first, into the square cell of side L; a bin grid
// of cells at least one largest diameter wide, so a disk can overlap only disks in its own
// and the eight surrounding bins.
void place_random(const SampleSpec& sp, std::mt19937_64& rng, double L, double dmax, Sample& out) {
  const int n = sp.n;
  const std::vector<double>& r = out.radius;
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return r[size_t(a)] > r[size_t(b)]; });
  const int nb = std::max(1, int(L / dmax));
  std::vector<int> head(size_t(nb) * nb, -1), next(size_t(n), -1);
  const auto bin = [nb](double s) { return std::min(nb - 1, int(s * nb)); };
  // The bins around b, each once also when the grid has fewer than three bins per side.
  const auto around = [nb](int b, int* out_bins) {
    if (nb < 3) {
      std::iota(out_bins, out_bins + nb, 0);
      return nb;
    }
    out_bins[0] = (b + nb - 1) % nb, out_bins[1] = b, out_bins[2] = (b + 1) % nb;
    return 3;
  };
  const auto is_free = [&](int i, double sx, double sy) {
    int bxs[3], bys[3];
    const int mx = around(bin(sx), bxs), my = around(bin(sy), bys);
    for (int a = 0; a < mx; ++a)
      for (int b = 0; b < my; ++b)
        for (int j = head[size_t(bys[b]) * nb + bxs[a]]; j >= 0; j = next[size_t(j)]) {
          double dx = sx - out.sx[size_t(j)], dy = sy - out.sy[size_t(j)];
          dx = (dx - std::round(dx)) * L, dy = (dy - std::round(dy)) * L;  // minimum image
          const double c = r[size_t(i)] + r[size_t(j)];
          if (dx * dx + dy * dy < c * c) return false;
        }
    return true;
  };
  constexpr int max_tries = 10000;
  std::uniform_real_distribution<double> U(0, 1);
  for (int k = 0; k < n; ++k) {
    const int i = order[size_t(k)];
    int t = 0;
    double sx, sy;
    do {
      if (++t > max_tries)
        refuse("solid_fraction", "random placement found no free spot for disk " + std::to_string(k + 1) + " of " +
                                     std::to_string(n) + " at solid fraction " + str(sp.solid_fraction) +
                                     "; lower it");
      sx = U(rng), sy = U(rng);
    } while (!is_free(i, sx, sy));
    out.sx[size_t(i)] = sx, out.sy[size_t(i)] = sy;
    int& h = head[size_t(bin(sy)) * nb + bin(sx)];
    next[size_t(i)] = h, h = i;
  }
}

}  // namespace

Sample generate_sample(const SampleSpec& sp) {
  validate(sp);
  const int n = sp.n;
  const bool uniform_radius = sp.sizes.kind == Kind::UniformRadius;
  const double rmin = 1.0 / (1.0 + sp.sizes.r_ratio), rmax = sp.sizes.r_ratio / (1.0 + sp.sizes.r_ratio);
  std::mt19937_64 rng(sp.seed);
  Sample out;
  out.radius = draw_radii(sp, rng, rmin, rmax);
  std::vector<double>& r = out.radius;
  double dsum = 0;
  for (double x : r) dsum += 2 * x;
  const double scale = n / dsum * sp.mean_diameter;
  for (auto& x : r) x *= scale;
  // UniformRadius: the law's largest diameter, as the app's generator always had it.
  const double dmax = uniform_radius ? 2 * rmax * scale : 2 * *std::max_element(r.begin(), r.end());
  double as = 0;
  for (double x : r) as += M_PI * x * x;
  // The cell compressed to solid fraction 0.9 must stay wider than two neighbour cutoffs.
  const auto check_width = [&](double side) {
    if (side < 2 * (dmax + sp.skin))
      refuse("n", std::to_string(n) +
                      " particles make a cell smaller than two particle diameters plus skin once compressed");
  };
  out.sx.resize(size_t(n));
  out.sy.resize(size_t(n));
  if (sp.placement == SampleSpec::Placement::Grid) {
    const int nx = int(std::ceil(std::sqrt(double(n)))), ny = (n + nx - 1) / nx;
    const double pitch = uniform_radius ? sp.grid_spacing * 2 * rmax * scale : sp.grid_spacing * dmax;
    for (int i = 0; i < n; ++i) {
      out.sx[size_t(i)] = (i % nx + 0.5) / nx;
      out.sy[size_t(i)] = (i / nx + 0.5) / ny;
    }
    out.h[0] = nx * pitch, out.h[3] = ny * pitch;
    check_width(std::sqrt(as / 0.9) * std::min(nx, ny) / std::max(nx, ny));
  } else {
    check_width(std::sqrt(as / 0.9));  // square
    const double L = std::sqrt(as / sp.solid_fraction);
    out.h[0] = L, out.h[3] = L;
    place_random(sp, rng, L, dmax, out);
  }
  return out;
}

}  // namespace protocol
