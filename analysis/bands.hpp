// Shear-band detection from a per-particle field (the local strain invariant, or the
// share of broken bonds): the admissible direction of largest periodic contrast is the
// first band family; the free orientation scan gives its measured angle near it; a
// second family (e.g. the conjugate bands) is kept when it is separated by at least
// family_separation_deg and strong enough. Bands of a family are the peaks of its
// periodic profile, their width the full width at half maximum. docs/analysis.md.
#pragma once

#include <vector>

#include "profile.hpp"
#include "scan.hpp"

namespace analysis {

struct BandOptions {
  int pmax = 3;                  // largest |p|, |q| of the admissible directions
  double min_period = 8;         // real length: spacing of periodic copies at least this
  ProfileOptions profile;
  ScanOptions scan;
  double min_contrast = 0.05;    // a family needs at least this periodic contrast
  double level = 0.5;            // band runs: above baseline + level (max - baseline)
  double noise_factor = 4;       // band height at least this many noise deviations
  double family_separation_deg = 30;
  double second_family_ratio = 0.3;  // second family contrast / first at least this
  double near_deg = 10;          // measured angle: scan maximum within this of the family
};

struct Family {
  Profile profile;
  std::vector<Band> bands;
  double measured_angle_deg = 0;
  const Direction& dir() const { return profile.dir; }
  double area_fraction() const;  // sum of widths / period
};

struct BandResult {
  Scan scan;
  std::vector<Profile> candidates;  // every admissible direction, with its contrast
  std::vector<Family> families;     // 0, 1 or 2, strongest first
  double area_fraction() const;     // union of the families' strips (independent on the torus)
  bool inside(const Vec2& s) const; // reduced position
};

BandResult detect_bands(const Mat2& h, const std::vector<Vec2>& s, const std::vector<double>& f,
                        const BandOptions& opt);

}  // namespace analysis
