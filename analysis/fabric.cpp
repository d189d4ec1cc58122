#include "fabric.hpp"

#include <algorithm>
#include <cmath>

namespace analysis {

Fabric fabric_of(const std::vector<Vec2>& normals) {
  Fabric f;
  f.contacts = int(normals.size());
  if (normals.empty()) return f;
  for (const auto& n : normals) f.phi += n * n.transpose() / n.squaredNorm();
  f.phi /= double(normals.size());
  Eigen::SelfAdjointEigenSolver<Mat2> es(f.phi);
  f.anisotropy = 2 * (es.eigenvalues()(1) - es.eigenvalues()(0));
  f.major_angle_deg = angle_to_horizontal_deg(es.eigenvectors().col(1));
  return f;
}

std::vector<Vec2> contact_normals(const Snapshot& sn) {
  std::vector<Vec2> out;
  out.reserve(sn.c.size());
  for (const auto& c : sn.c)
    if (c.l.squaredNorm() > 0) out.push_back(c.l.normalized());
  return out;
}

std::vector<double> orientation_density(const std::vector<Vec2>& normals, int nbins) {
  std::vector<double> h(size_t(std::max(1, nbins)), 0);
  if (normals.empty()) return h;
  for (const auto& n : normals) {
    const int b = std::min(int(h.size()) - 1, int(angle_to_horizontal_deg(n) / 180.0 * double(h.size())));
    h[size_t(b)] += 1;
  }
  const double w = kPi / double(h.size());
  for (auto& x : h) x /= double(normals.size()) * w;
  return h;
}

SizeStats size_stats(const std::vector<double>& d, int nbins) {
  SizeStats st;
  if (d.empty()) return st;
  st.d_min = *std::min_element(d.begin(), d.end());
  st.d_max = *std::max_element(d.begin(), d.end());
  double s = 0, s2 = 0;
  for (double x : d) { s += x; s2 += x * x; }
  st.d_mean = s / double(d.size());
  st.d_std = std::sqrt(std::max(0.0, s2 / double(d.size()) - st.d_mean * st.d_mean));
  const int nb = std::max(1, nbins);
  const double lo = st.d_min, span = std::max(st.d_max - st.d_min, 1e-12);
  st.edges.resize(size_t(nb + 1));
  st.count.assign(size_t(nb), 0);
  for (int k = 0; k <= nb; ++k) st.edges[size_t(k)] = lo + span * k / nb;
  for (double x : d) st.count[size_t(std::min(nb - 1, int((x - lo) / span * nb)))] += 1;
  return st;
}

}  // namespace analysis
