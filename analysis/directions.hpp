// Admissible band directions of a periodic cell. A straight band closes on itself
// only along a lattice vector a = h (p, q)^T, p and q coprime integers: p u + q v
// (for the diagonal biaxial cell of sides L1 (axial) x L2, a = (p L1, q L2) and
// tan(angle to the horizontal) = p L1 / (q L2)). The reduced coordinate
// phi = q s1 - p s2 (mod 1) is constant along such a band and periodic on the torus;
// w = phi * period is the real distance along the unit normal, with period = A / |a|
// the spacing between the band's periodic copies.
#pragma once

#include <vector>

#include "geometry.hpp"

namespace analysis {

struct Direction {
  int p = 1, q = 0;
  Vec2 a{0, 0};          // lattice vector h (p, q)
  Vec2 normal{0, 0};     // unit normal, grad(phi) / |grad(phi)|
  double angle_deg = 0;  // of a, to the horizontal (axis 2), in [0, 180)
  double period = 0;     // A / |a|
  double phi(const Vec2& s) const;  // in [0, 1), s reduced (any image)
};

Direction make_direction(const Mat2& h, int p, int q);

// Coprime (p, q) with |p|, |q| <= pmax, one of each +- pair, whose period is at least
// min_period; ordered by angle.
std::vector<Direction> admissible_directions(const Mat2& h, int pmax, double min_period);

// Index in dirs of the direction nearest in angle to angle_deg (-1 if dirs is empty).
int nearest_direction(const std::vector<Direction>& dirs, double angle_deg);

}  // namespace analysis
