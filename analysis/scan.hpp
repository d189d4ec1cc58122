// Orientation scan of a per-particle field, free of the admissible directions: in
// circular windows (a grid of w x w centres, radius a fraction of the narrower cell
// width, so that each particle appears at most once per window) the field is binned
// along the normal of each candidate angle and the mean binned_contrast over the
// windows is recorded; the angle of a straight band maximises it.
#pragma once

#include <vector>

#include "geometry.hpp"

namespace analysis {

struct ScanOptions {
  double step_deg = 0.5;
  double bin = 1.0;            // real length
  int windows = 3;             // per side
  double radius_fraction = 0.45;
};

struct Scan {
  std::vector<double> angle_deg, contrast;
  // Angle of the largest contrast within +-half_range of around_deg (parabolic refinement).
  double best_near(double around_deg, double half_range_deg) const;
  double best() const { return best_near(90, 90); }
};

Scan angle_scan(const Mat2& h, const std::vector<Vec2>& s, const std::vector<double>& f, const ScanOptions& opt);

}  // namespace analysis
