// Periodic profile of a per-particle field along the normal of an admissible band
// direction, its contrast, and the bands it shows (peaks, full width at half maximum).
#pragma once

#include <vector>

#include "directions.hpp"

namespace analysis {

struct ProfileOptions {
  double bin = 0.25;           // profile bin, real length (<d> units)
  double sigma = 0.75;         // Gaussian smoothing of the profile, real length
  double contrast_bin = 1.0;   // bin of the contrast measure, real length
};

// Adjusted correlation ratio (one-way ANOVA eta^2 corrected for the number of bins):
// the share of the field's variance explained by the bin means, about 0 for no
// structure whatever the number of bins. coord in [0, range); NaN values skipped.
double binned_contrast(const std::vector<double>& coord, const std::vector<double>& f, double range, double bin);

struct Profile {
  Direction dir;
  double bin = 0;               // real bin width (period / nbins)
  std::vector<double> count;    // particles per bin
  std::vector<double> mean;     // field mean per bin (NaN when empty)
  std::vector<double> smooth;   // Nadaraya-Watson Gaussian smoothing, periodic
  double contrast = 0;          // binned_contrast at contrast_bin
  double noise = 0;             // expected standard deviation of smooth from noise alone
  double baseline = 0;          // median of smooth
  double w(size_t b) const { return (double(b) + 0.5) * bin; }
};

// s: reduced positions (any image); f: field (NaN skipped).
Profile periodic_profile(const Direction& dir, const std::vector<Vec2>& s, const std::vector<double>& f,
                         const ProfileOptions& opt);

struct Band {
  double center_w = 0;  // position of the maximum along the normal, in [0, period)
  double left_w = 0, right_w = 0;  // half-maximum crossings, unwrapped: left <= center <= right
  double width = 0;     // right - left (real length)
  double height = 0;    // maximum above the baseline
  bool contains(double w, double period) const;  // w taken mod period
};

// Runs of the smoothed profile above baseline + level (max - baseline), one band each
// with its own half-maximum width; bands lower than noise_factor * noise are dropped.
std::vector<Band> find_bands(const Profile& prof, double level, double noise_factor);

}  // namespace analysis
