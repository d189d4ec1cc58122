#include "scan.hpp"

#include <algorithm>
#include <cmath>

#include "profile.hpp"

namespace analysis {

double Scan::best_near(double around_deg, double half_range_deg) const {
  const int n = int(angle_deg.size());
  if (n == 0) return around_deg;
  // Three-point circular smoothing, then the maximum in range, refined by a parabola.
  std::vector<double> c(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k)
    c[size_t(k)] = (contrast[size_t((k + n - 1) % n)] + 2 * contrast[size_t(k)] + contrast[size_t((k + 1) % n)]) / 4;
  int best = -1;
  for (int k = 0; k < n; ++k)
    if (angle_distance_deg(angle_deg[size_t(k)], around_deg) <= half_range_deg + 1e-9 &&
        (best < 0 || c[size_t(k)] > c[size_t(best)]))
      best = k;
  if (best < 0) return around_deg;
  const double y0 = c[size_t((best + n - 1) % n)], y1 = c[size_t(best)], y2 = c[size_t((best + 1) % n)];
  const double den = y0 - 2 * y1 + y2;
  const double step = n > 1 ? 180.0 / n : 0;
  double off = den < 0 ? 0.5 * (y0 - y2) / den : 0;
  off = std::max(-0.5, std::min(0.5, off));
  double a = angle_deg[size_t(best)] + off * step;
  a = std::fmod(a + 180.0, 180.0);
  return a;
}

Scan angle_scan(const Mat2& h, const std::vector<Vec2>& s, const std::vector<double>& f, const ScanOptions& opt) {
  const double area = std::abs(h.determinant());
  const double wmin = std::min(area / h.col(0).norm(), area / h.col(1).norm());
  const double R = opt.radius_fraction * wmin;
  const int W = std::max(1, opt.windows);
  struct Pt { double x1, x2, f; };
  std::vector<std::vector<Pt>> win;
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b) {
      const Vec2 c((a + 0.5) / W, (b + 0.5) / W);
      std::vector<Pt> pts;
      for (size_t i = 0; i < s.size(); ++i) {
        if (!std::isfinite(f[i])) continue;
        const Vec2 x = h * min_image(s[i] - c);
        if (x.squaredNorm() < R * R) pts.push_back({x.x(), x.y(), f[i]});
      }
      win.push_back(std::move(pts));
    }
  Scan sc;
  const int na = std::max(1, int(std::lround(180.0 / opt.step_deg)));
  std::vector<double> coord, val;
  for (int k = 0; k < na; ++k) {
    const double t = k * 180.0 / na;
    const double rad = t * kPi / 180.0;
    const double n1 = std::cos(rad), n2 = -std::sin(rad);  // unit normal of direction (sin t, cos t)
    double acc = 0;
    for (const auto& pts : win) {
      coord.resize(pts.size());
      val.resize(pts.size());
      for (size_t i = 0; i < pts.size(); ++i) {
        coord[i] = std::min(2 * R * (1 - 1e-12), std::max(0.0, n1 * pts[i].x1 + n2 * pts[i].x2 + R));
        val[i] = pts[i].f;
      }
      acc += binned_contrast(coord, val, 2 * R, opt.bin);
    }
    sc.angle_deg.push_back(t);
    sc.contrast.push_back(acc / double(win.size()));
  }
  return sc;
}

}  // namespace analysis
