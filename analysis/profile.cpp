#include "profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace analysis {

double binned_contrast(const std::vector<double>& coord, const std::vector<double>& f, double range, double bin) {
  const int nb = std::max(1, int(std::lround(range / bin)));
  std::vector<double> n(size_t(nb), 0), s(size_t(nb), 0);
  double N = 0, S = 0, S2 = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    if (!std::isfinite(f[i])) continue;
    int b = int(std::floor(coord[i] / range * nb));
    b = std::min(nb - 1, std::max(0, b));
    n[size_t(b)] += 1; s[size_t(b)] += f[i];
    N += 1; S += f[i]; S2 += f[i] * f[i];
  }
  if (N < 3) return 0;
  const double m = S / N, sst = S2 - N * m * m;
  if (!(sst > 0)) return 0;
  double ssb = 0;
  int k = 0;
  for (int b = 0; b < nb; ++b)
    if (n[size_t(b)] > 0) { const double mb = s[size_t(b)] / n[size_t(b)]; ssb += n[size_t(b)] * (mb - m) * (mb - m); ++k; }
  if (N - k < 1) return 0;
  const double eta2 = std::min(1.0, ssb / sst);
  return 1 - (1 - eta2) * (N - 1) / (N - k);
}

Profile periodic_profile(const Direction& dir, const std::vector<Vec2>& s, const std::vector<double>& f,
                         const ProfileOptions& opt) {
  Profile pr;
  pr.dir = dir;
  const int nb = std::max(8, int(std::lround(dir.period / opt.bin)));
  pr.bin = dir.period / nb;
  pr.count.assign(size_t(nb), 0);
  std::vector<double> sum(size_t(nb), 0), sum2(size_t(nb), 0);
  std::vector<double> coord(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    coord[i] = dir.phi(s[i]) * dir.period;
    if (!std::isfinite(f[i])) continue;
    const int b = std::min(nb - 1, int(coord[i] / pr.bin));
    pr.count[size_t(b)] += 1; sum[size_t(b)] += f[i]; sum2[size_t(b)] += f[i] * f[i];
  }
  pr.contrast = binned_contrast(coord, f, dir.period, opt.contrast_bin);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  pr.mean.assign(size_t(nb), nan);
  double N = 0, ssw = 0;
  int k = 0;
  for (int b = 0; b < nb; ++b) {
    if (pr.count[size_t(b)] <= 0) continue;
    pr.mean[size_t(b)] = sum[size_t(b)] / pr.count[size_t(b)];
    ssw += sum2[size_t(b)] - pr.count[size_t(b)] * pr.mean[size_t(b)] * pr.mean[size_t(b)];
    N += pr.count[size_t(b)];
    ++k;
  }
  // Periodic Gaussian kernel, normalised to unit sum.
  const int M = std::max(1, int(std::ceil(4 * opt.sigma / pr.bin)));
  std::vector<double> K(size_t(2 * M + 1));
  double ks = 0, ks2 = 0;
  for (int d = -M; d <= M; ++d) {
    const double x = d * pr.bin / std::max(opt.sigma, 1e-12);
    K[size_t(d + M)] = std::exp(-0.5 * x * x);
    ks += K[size_t(d + M)];
  }
  for (auto& x : K) { x /= ks; ks2 += x * x; }
  pr.smooth.assign(size_t(nb), nan);
  for (int b = 0; b < nb; ++b) {
    double a = 0, c = 0;
    for (int d = -M; d <= M; ++d) {
      const int bb = ((b + d) % nb + nb) % nb;
      a += K[size_t(d + M)] * sum[size_t(bb)];
      c += K[size_t(d + M)] * pr.count[size_t(bb)];
    }
    if (c > 0) pr.smooth[size_t(b)] = a / c;
  }
  std::vector<double> fin;
  for (double x : pr.smooth) if (std::isfinite(x)) fin.push_back(x);
  if (!fin.empty()) {
    std::nth_element(fin.begin(), fin.begin() + long(fin.size() / 2), fin.end());
    pr.baseline = fin[fin.size() / 2];
  }
  if (N > k && k > 0) {
    const double sw = std::sqrt(std::max(0.0, ssw / (N - k)));
    const double neff = (N / nb) / ks2;
    pr.noise = sw / std::sqrt(std::max(neff, 1.0));
  }
  return pr;
}

bool Band::contains(double w, double period) const {
  // Shift w into [left, left + period) and compare.
  const double x = left_w + std::fmod(std::fmod(w - left_w, period) + period, period);
  return x <= right_w;
}

std::vector<Band> find_bands(const Profile& prof, double level, double noise_factor) {
  std::vector<Band> out;
  const int nb = int(prof.smooth.size());
  if (nb == 0) return out;
  std::vector<double> P(prof.smooth);
  for (auto& x : P) if (!std::isfinite(x)) x = prof.baseline;
  const double top = *std::max_element(P.begin(), P.end());
  const double base = prof.baseline;
  if (!(top - base > noise_factor * prof.noise) || !(top > base)) return out;
  const double T = base + level * (top - base);
  std::vector<char> above(static_cast<size_t>(nb));
  for (int b = 0; b < nb; ++b) above[size_t(b)] = P[size_t(b)] > T;
  // Start the periodic sweep at a bin below the threshold.
  int start = -1;
  for (int b = 0; b < nb; ++b) if (!above[size_t(b)]) { start = b; break; }
  if (start < 0) return out;
  struct Run { int a, e; };  // unwrapped bin indices a..e inclusive, all above
  std::vector<Run> runs;
  for (int t = 1; t <= nb; ++t) {
    const int b = start + t;
    if (above[size_t(b % nb)] && !above[size_t((b - 1) % nb)]) runs.push_back({b, b});
    if (above[size_t(b % nb)]) runs.back().e = b;
  }
  auto at = [&](int b) { return P[size_t(((b % nb) + nb) % nb)]; };
  const double bw = prof.bin;
  for (size_t r = 0; r < runs.size(); ++r) {
    const Run& R = runs[r];
    int m = R.a;
    for (int b = R.a; b <= R.e; ++b) if (at(b) > at(m)) m = b;
    const double H = at(m) - base;
    if (H < noise_factor * prof.noise) continue;
    const double half = base + 0.5 * H;
    // Limits: the lowest bin in the gap to each neighbouring run (periodic).
    const int lo_lim = r > 0 ? runs[r - 1].e : runs.back().e - nb;
    const int hi_lim = r + 1 < runs.size() ? runs[r + 1].a : runs.front().a + nb;
    int lmin = R.a, rmin = R.e;
    for (int b = R.a; b > lo_lim; --b) if (at(b) < at(lmin)) lmin = b;
    for (int b = R.e; b < hi_lim; ++b) if (at(b) < at(rmin)) rmin = b;
    // Walk down to the half level (linear interpolation between bin centres).
    double left = (lmin + 0.5) * bw, right = (rmin + 0.5) * bw;
    for (int b = m; b > lmin; --b)
      if (at(b - 1) < half) { const double f = (at(b) - half) / (at(b) - at(b - 1)); left = (b + 0.5 - f) * bw; break; }
    for (int b = m; b < rmin; ++b)
      if (at(b + 1) < half) { const double f = (at(b) - half) / (at(b) - at(b + 1)); right = (b + 0.5 + f) * bw; break; }
    Band band;
    band.center_w = (m + 0.5) * bw;
    const double shift = std::floor(band.center_w / prof.dir.period) * prof.dir.period;
    band.center_w -= shift; band.left_w = left - shift; band.right_w = right - shift;
    band.width = band.right_w - band.left_w;
    band.height = H;
    out.push_back(band);
  }
  std::sort(out.begin(), out.end(), [](const Band& a, const Band& b) { return a.center_w < b.center_w; });
  return out;
}

}  // namespace analysis
