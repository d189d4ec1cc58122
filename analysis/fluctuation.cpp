#include "fluctuation.hpp"

#include <algorithm>

namespace analysis {

Vec2 fluctuation(const Mat2& h, const Vec2& s, const Int2& im, const Vec2& s0) {
  return h * (s + im.cast<double>() - s0);
}

Vec2 fluctuation_from_displacement(const Mat2& h, const Mat2& h_ref, const Vec2& s, const Int2& im, const Vec2& s0) {
  const Vec2 r0 = h_ref * s0;
  const Vec2 u = h * (s + im.cast<double>()) - r0;
  const Mat2 eps = h * h_ref.inverse() - Mat2::Identity();
  return u - eps * r0;
}

std::vector<Vec2> fluctuations(const Snapshot& sn) {
  std::vector<Vec2> du(sn.p.size());
  for (size_t g = 0; g < sn.p.size(); ++g) du[g] = fluctuation(sn.h, sn.p[g].s, sn.p[g].im, sn.p[g].s0);
  return du;
}

double fluctuation_file_mismatch(const Snapshot& sn) {
  double m = 0;
  const auto du = fluctuations(sn);
  for (size_t g = 0; g < du.size(); ++g) m = std::max(m, (du[g] - sn.p[g].du).norm());
  return m;
}

}  // namespace analysis
