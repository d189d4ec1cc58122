#include "measures.hpp"

#include <cmath>

#include "block_reduce.hpp"

namespace protocol {

double total_mass(const dem::Particles& p) {
  auto rad = p.radius;
  const dem::DiskMaterial mat = p.material;
  return dem::ordered_sum<double>("dem::total_mass", p.n,
                                  KOKKOS_LAMBDA(int i, double& acc) { acc += mat.mass(rad(i)); });
}

double solid_area(const dem::Particles& p) {
  auto rad = p.radius;
  return dem::ordered_sum<double>("dem::solid_area", p.n,
                                  KOKKOS_LAMBDA(int i, double& acc) { acc += M_PI * rad(i) * rad(i); });
}

double load_sign(const Stage& st) { return st.driver() == 1 ? -st.direction() : st.direction(); }

CurvePoint load_point(const Stage& st, const Row& r, const double* start) {
  const int d = st.driver();
  const double dir = st.direction();
  const double x = d == 0 ? r.eps11 : d == 1 ? r.eps22 : r.gamma;
  return {dir * (x - start[d < 0 ? 0 : d]), load_sign(st) * (d == 2 ? r.s12 : r.q)};
}

CurveMeasures curve_measures(const std::vector<CurvePoint>& curve) {
  CurveMeasures m;
  if (curve.empty()) return m;
  m.peak_q = -1e300;
  for (const auto& c : curve)
    if (c.q > m.peak_q) { m.peak_q = c.q; m.peak_eps11 = c.eps11; }
  const double e_end = curve.back().eps11, e_q = 0.75 * e_end;
  double qs = 0;
  int nq = 0;
  for (const auto& c : curve)
    if (c.eps11 >= e_q) { qs += c.q; ++nq; }
  m.residual_q = nq ? qs / nq : 0;
  // Onset: the first strain after the peak where q, averaged over a 0.5 % strain window,
  // has come down to within 10 % of the drop from peak to residual.
  m.onset_eps11 = e_end;
  for (const auto& a : curve) {
    if (a.eps11 <= m.peak_eps11) continue;
    double qs_w = 0;
    int nw = 0;
    for (const auto& c : curve)
      if (std::abs(c.eps11 - a.eps11) <= 0.0025) { qs_w += c.q; ++nw; }
    if (qs_w / nw - m.residual_q <= 0.1 * (m.peak_q - m.residual_q)) { m.onset_eps11 = a.eps11; break; }
  }
  return m;
}

}  // namespace protocol
