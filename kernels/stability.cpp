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

}  // namespace dem
