#include "cell.hpp"

#include <cmath>

namespace dem {

void Cell::apply_rates() {
  for (int k = 0; k < 4; ++k)
    if (!stress_controlled(k)) {
      comp(hd, k) = comp(rate, k);
      comp(hdd, k) = 0;
      comp(hddd, k) = 0;
    }
}

Mat2 Cell::acceleration(const Mat2& stress) const {
  const Mat2 drive = (h.det() / mass) * ((stress - sigma_ext) * h.inverse().transpose());
  Mat2 acc;
  for (int k = 0; k < 4; ++k)
    if (stress_controlled(k)) comp(acc, k) = comp(drive, k) - damping / mass * comp(hd, k);
  return acc;
}

Vec2 Cell::widths() const {
  // Width along reduced axis k: area / length of the other cell vector.
  const real A = std::abs(h.det());
  const real lu = std::sqrt(h.xx * h.xx + h.yx * h.yx);
  const real lv = std::sqrt(h.xy * h.xy + h.yy * h.yy);
  return {A / lv, A / lu};
}

}  // namespace dem
