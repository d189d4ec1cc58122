#include "stability.hpp"

#include <array>
#include <cmath>

namespace dem {

namespace {

// One step of each scheme on x'' = -h^2 x - 2 zeta h x' (dt = 1), state as a vector.
using State = std::array<double, 4>;
State step(Integrator scheme, State x, double h, double zeta) {
  if (scheme == Integrator::Gear) {  // x, x', x'', x''' (unscaled), corrector 1/6, 5/6, 1, 1/3
    x[0] += x[1] + x[2] / 2 + x[3] / 6; x[1] += x[2] + x[3] / 2; x[2] += x[3];
    const double acc = -h * h * x[0] - 2 * zeta * h * x[1], d = acc - x[2];
    x[0] += d / 12; x[1] += 5 * d / 12; x[2] = acc; x[3] += d;
  } else {  // x, v, a: kick, drift, force at the half-step velocity, kick
    x[1] += x[2] / 2; x[0] += x[1];
    x[2] = -h * h * x[0] - 2 * zeta * h * x[1];
    x[1] += x[2] / 2;
  }
  return x;
}

using Matrix = std::array<State, 4>;  // rows
Matrix multiply(const Matrix& a, const Matrix& b) {
  Matrix c{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

}  // namespace

// Spectral radius of the one-step map M as lim |M^n|^(1/n), n = 2^40 by repeated
// squaring with rescaling: a transient factor C of a non-normal map biases it by only
// ln(C) / 2^40.
double linear_growth(Integrator scheme, double h, double zeta) {
  Matrix m{};
  for (int j = 0; j < 4; ++j) {
    State e{};
    e[j] = 1;
    const State col = step(scheme, e, h, zeta);
    for (int i = 0; i < 4; ++i) m[i][j] = col[i];
  }
  double log_scale = 0;  // ln of the factor divided out of M^(2^k)
  for (int k = 0; k < 40; ++k) {
    m = multiply(m, m);
    double s = 0;
    for (const auto& row : m)
      for (double v : row) s = std::fmax(s, std::fabs(v));
    if (s == 0 || !std::isfinite(s)) return s == 0 ? 0 : HUGE_VAL;
    for (auto& row : m)
      for (double& v : row) v /= s;
    log_scale = 2 * log_scale + std::log(s);
  }
  return std::exp(log_scale / std::ldexp(1.0, 40));
}

double stable_omega_dt(Integrator scheme, double zeta) {
  auto unstable = [&](double h) { return linear_growth(scheme, h, zeta) > 1 + 1e-9; };
  double lo = 0, hi = 0.01;
  while (!unstable(hi) && hi < 10) { lo = hi; hi += 0.01; }
  for (int it = 0; it < 40; ++it) {
    const double m = 0.5 * (lo + hi);
    (unstable(m) ? hi : lo) = m;
  }
  return lo;
}

double restitution_dt_fraction(Integrator scheme, double zeta) {
  constexpr int kRows = 25;
  constexpr double kZeta[kRows] = {0,    0.025, 0.05, 0.075, 0.1, 0.125, 0.15, 0.175, 0.2,  0.225, 0.25, 0.275, 0.3,
                                   0.35, 0.4,   0.45, 0.5,   0.55, 0.6,  0.65, 0.7,   0.75, 0.8,   0.85, 0.9};
  // Steps per tc (1 / dt_fraction) that keep the restitution within 2 %.
  constexpr double kGear[kRows] = {9.39, 12.7, 18.4, 26.8, 35.4, 44.9, 56.9, 61.6, 70.8, 75.1, 82.9, 82.9, 106,
                                   106,  142,  154,  154,  183,  183,  219,  257,  257,  272,  278,  283};
  constexpr double kVerlet[kRows] = {8.61, 11.2, 16.9, 23.7, 33.8, 37.3, 49.2, 62.3, 73,  89,   98.3, 109, 116,
                                     133,  189,  189,  260,  298,  378,  426,  573,  712,  977, 1550, 2790};
  const double* steps = scheme == Integrator::Gear ? kGear : kVerlet;
  if (zeta <= kZeta[0]) return 1 / steps[0];
  for (int k = 1; k < kRows; ++k)
    if (zeta <= kZeta[k]) {
      const double w = (zeta - kZeta[k - 1]) / (kZeta[k] - kZeta[k - 1]);
      return 1 / (steps[k - 1] + w * (steps[k] - steps[k - 1]));
    }
  return 1 / steps[kRows - 1];
}

}  // namespace dem
