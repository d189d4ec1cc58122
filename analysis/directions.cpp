#include "directions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

namespace analysis {

double Direction::phi(const Vec2& s) const { return wrap01(q * s.x() - p * s.y()); }

Direction make_direction(const Mat2& h, int p, int q) {
  Direction d;
  d.p = p;
  d.q = q;
  d.a = h * Vec2(p, q);
  const Vec2 g = h.inverse().transpose() * Vec2(q, -p);  // grad of phi in real space
  d.normal = g.normalized();
  d.period = 1.0 / g.norm();  // = A / |a|
  d.angle_deg = angle_to_horizontal_deg(d.a);
  return d;
}

std::vector<Direction> admissible_directions(const Mat2& h, int pmax, double min_period) {
  std::vector<Direction> out;
  for (int p = 0; p <= pmax; ++p)
    for (int q = -pmax; q <= pmax; ++q) {
      if (std::gcd(std::abs(p), std::abs(q)) != 1) continue;
      if (p == 0 && q != 1) continue;  // (0, -1) is (0, 1)
      const Direction d = make_direction(h, p, q);
      if (d.period >= min_period) out.push_back(d);
    }
  std::sort(out.begin(), out.end(), [](const Direction& a, const Direction& b) { return a.angle_deg < b.angle_deg; });
  return out;
}

int nearest_direction(const std::vector<Direction>& dirs, double angle_deg) {
  int best = -1;
  double bd = 1e300;
  for (size_t k = 0; k < dirs.size(); ++k) {
    const double d = angle_distance_deg(dirs[k].angle_deg, angle_deg);
    if (d < bd) { bd = d; best = int(k); }
  }
  return best;
}

}  // namespace analysis
