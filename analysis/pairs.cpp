#include "pairs.hpp"

#include <algorithm>
#include <cmath>

namespace analysis {

Config current_config(const Snapshot& sn) {
  Config c;
  c.h = sn.h;
  c.su.resize(sn.p.size());
  for (size_t g = 0; g < sn.p.size(); ++g) c.su[g] = sn.p[g].su();
  return c;
}

Config reference_config(const Snapshot& sn) {
  Config c;
  c.h = sn.h_ref;
  c.su.resize(sn.p.size());
  for (size_t g = 0; g < sn.p.size(); ++g) c.su[g] = sn.p[g].s0;
  return c;
}

Int2 pair_shift(const Config& cfg, int i, int j) { return image_shift(cfg.su[size_t(j)] - cfg.su[size_t(i)]); }

std::vector<Pair> find_pairs(const Config& cfg, const std::vector<double>& radius, double gap) {
  const int n = int(cfg.su.size());
  std::vector<Pair> out;
  if (n < 2) return out;
  const double rmax = *std::max_element(radius.begin(), radius.end());
  const double cut = 2 * rmax + gap;
  const double area = std::abs(cfg.h.determinant());
  // Cell widths across each pair of faces: the number of bins that fit along each reduced axis.
  const double w0 = area / cfg.h.col(1).norm(), w1 = area / cfg.h.col(0).norm();
  const int nb0 = int(std::floor(w0 / cut)), nb1 = int(std::floor(w1 / cut));
  auto test = [&](int i, int j) {
    const Vec2 ds = cfg.su[size_t(j)] - cfg.su[size_t(i)];
    const Int2 k = image_shift(ds);
    const Vec2 l = cfg.h * (ds + k.cast<double>());
    const double c = radius[size_t(i)] + radius[size_t(j)] + gap;
    if (l.squaredNorm() < c * c) out.push_back({std::min(i, j), std::max(i, j), i < j ? k : Int2(-k)});
  };
  if (nb0 < 3 || nb1 < 3) {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) test(i, j);
  } else {
    std::vector<int> head(size_t(nb0 * nb1), -1), next(size_t(n), -1), bin(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Vec2 s = wrap01(cfg.su[size_t(i)]);
      const int b0 = std::min(nb0 - 1, int(s.x() * nb0)), b1 = std::min(nb1 - 1, int(s.y() * nb1));
      bin[size_t(i)] = b0 * nb1 + b1;
      next[size_t(i)] = head[size_t(bin[size_t(i)])];
      head[size_t(bin[size_t(i)])] = i;
    }
    for (int i = 0; i < n; ++i) {
      const int b0 = bin[size_t(i)] / nb1, b1 = bin[size_t(i)] % nb1;
      for (int d0 = -1; d0 <= 1; ++d0)
        for (int d1 = -1; d1 <= 1; ++d1) {
          const int c0 = (b0 + d0 + nb0) % nb0, c1 = (b1 + d1 + nb1) % nb1;
          for (int j = head[size_t(c0 * nb1 + c1)]; j >= 0; j = next[size_t(j)])
            if (j > i) test(i, j);
        }
    }
  }
  std::sort(out.begin(), out.end(), [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  return out;
}

}  // namespace analysis
