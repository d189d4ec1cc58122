#include "decomposition.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace dem {

Vec2 reduced_widths(const Cell& cell, real rc) {
  const Vec2 w = cell.widths();
  return {rc / w.x, rc / w.y};
}

Decomposition choose_grid(int P, const Cell& cell, real rc, int rank) {
  if (P < 1) throw std::invalid_argument("choose_grid: no ranks");
  const Vec2 w = reduced_widths(cell, rc);
  double best = std::numeric_limits<double>::infinity();
  int bx = 0;
  for (int px = 1; px <= P; ++px) {
    if (P % px) continue;
    const int py = P / px;
    // One column or row needs no halo in that direction (the minimum image covers it).
    const bool fits = (px == 1 || real(1) / real(px) >= w.x) && (py == 1 || real(1) / real(py) >= w.y);
    const double cost = (px > 1 ? double(px) * w.x : 0) + (py > 1 ? double(py) * w.y : 0);
    if (fits && cost < best) { best = cost; bx = px; }
  }
  if (!bx)
    throw std::runtime_error("no grid of " + std::to_string(P) + " ranks has regions at least one neighbour cutoff (" +
                             std::to_string(double(rc)) + ") wide in this cell: use fewer ranks");
  return Decomposition::grid(bx, P / bx, rank);
}

}  // namespace dem
