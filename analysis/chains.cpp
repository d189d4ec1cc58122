#include "chains.hpp"

namespace analysis {

bool outside_cell(const Mat2& h, const Vec2& x) {
  const Vec2 s = h.inverse() * x;
  const double tol = 1e-12;
  return s.x() < -tol || s.y() < -tol || s.x() >= 1 + tol || s.y() >= 1 + tol;
}

std::vector<Segment> contact_segments(const Snapshot& sn) {
  std::vector<Segment> out;
  out.reserve(sn.c.size() + sn.c.size() / 8);
  for (size_t k = 0; k < sn.c.size(); ++k) {
    const Contact& c = sn.c[k];
    out.push_back({c.xi, c.xi + c.l, int(k), false});
    if (outside_cell(sn.h, c.xi + c.l)) {
      const Vec2 xj = sn.p[size_t(c.j)].x;
      out.push_back({xj - c.l, xj, int(k), true});
    }
  }
  return out;
}

}  // namespace analysis
