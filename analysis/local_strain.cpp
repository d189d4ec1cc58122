#include "local_strain.hpp"

#include <cmath>
#include <limits>

namespace analysis {

double StrainTensor::q() const { return std::sqrt(0.25 * (e11 - e22) * (e11 - e22) + e12 * e12); }

StrainTensor strain_of(const Mat2& F) {
  const Mat2 e = Mat2::Identity() - 0.5 * (F + F.transpose());
  return {e(0, 0), e(1, 1), e(0, 1)};
}

std::vector<double> LocalStrain::eps_q() const {
  std::vector<double> q(eps.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < eps.size(); ++i)
    if (valid[i]) q[i] = eps[i].q();
  return q;
}

LocalStrain local_strain(const Config& ref, const Config& cur, const std::vector<Pair>& pairs) {
  const size_t n = ref.su.size();
  std::vector<Mat2> A(n, Mat2::Zero()), B(n, Mat2::Zero());
  LocalStrain out;
  out.neighbours.assign(n, 0);
  for (const auto& pr : pairs) {
    const Vec2 l0 = ref.branch(pr.i, pr.j, pr.k), l = cur.branch(pr.i, pr.j, pr.k);
    // (l0, l) for i and (-l0, -l) for j contribute the same outer products.
    const Mat2 a = l0 * l0.transpose(), b = l * l0.transpose();
    A[size_t(pr.i)] += a; B[size_t(pr.i)] += b; ++out.neighbours[size_t(pr.i)];
    A[size_t(pr.j)] += a; B[size_t(pr.j)] += b; ++out.neighbours[size_t(pr.j)];
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.F.assign(n, Mat2::Constant(nan));
  out.eps.assign(n, StrainTensor{nan, nan, nan});
  out.d2min.assign(n, nan);
  out.valid.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (out.neighbours[i] < 2) continue;
    Eigen::SelfAdjointEigenSolver<Mat2> es(A[i]);
    const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(1);
    if (!(lmax > 0) || lmin < 1e-3 * lmax) continue;  // neighbours (nearly) on one line
    out.F[i] = B[i] * A[i].inverse();
    out.eps[i] = strain_of(out.F[i]);
    out.valid[i] = 1;
    out.d2min[i] = 0;
  }
  for (const auto& pr : pairs) {
    const Vec2 l0 = ref.branch(pr.i, pr.j, pr.k), l = cur.branch(pr.i, pr.j, pr.k);
    for (int e : {pr.i, pr.j})
      if (out.valid[size_t(e)]) out.d2min[size_t(e)] += (l - out.F[size_t(e)] * l0).squaredNorm();
  }
  for (size_t i = 0; i < n; ++i)
    if (out.valid[i]) out.d2min[i] /= out.neighbours[i];
  return out;
}

}  // namespace analysis
