#include "bands.hpp"

#include <algorithm>
#include <cmath>

namespace analysis {

double Family::area_fraction() const {
  double w = 0;
  for (const auto& b : bands) w += b.width;
  return std::min(1.0, w / profile.dir.period);
}

double BandResult::area_fraction() const {
  // Strips of two different lattice directions meet in a fraction f1 f2 of the torus.
  double out = 1;
  for (const auto& fam : families) out *= 1 - fam.area_fraction();
  return 1 - out;
}

bool BandResult::inside(const Vec2& s) const {
  for (const auto& fam : families) {
    const double w = fam.dir().phi(s) * fam.dir().period;
    for (const auto& b : fam.bands)
      if (b.contains(w, fam.dir().period)) return true;
  }
  return false;
}

BandResult detect_bands(const Mat2& h, const std::vector<Vec2>& s, const std::vector<double>& f,
                        const BandOptions& opt) {
  BandResult res;
  res.scan = angle_scan(h, s, f, opt.scan);
  for (const auto& d : admissible_directions(h, opt.pmax, opt.min_period))
    res.candidates.push_back(periodic_profile(d, s, f, opt.profile));
  std::vector<size_t> order(res.candidates.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return res.candidates[a].contrast > res.candidates[b].contrast; });
  for (size_t k : order) {
    const Profile& pr = res.candidates[k];
    if (pr.contrast < opt.min_contrast) break;
    if (!res.families.empty()) {
      const Family& first = res.families.front();
      if (angle_distance_deg(pr.dir.angle_deg, first.dir().angle_deg) < opt.family_separation_deg) continue;
      if (pr.contrast < opt.second_family_ratio * first.profile.contrast) break;
    }
    Family fam;
    fam.profile = pr;
    fam.bands = find_bands(pr, opt.level, opt.noise_factor);
    if (fam.bands.empty()) continue;
    fam.measured_angle_deg = res.scan.best_near(pr.dir.angle_deg, opt.near_deg);
    res.families.push_back(std::move(fam));
    if (res.families.size() == 2) break;
  }
  return res;
}

}  // namespace analysis
