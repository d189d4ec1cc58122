#include "diagnostics.hpp"

#include "block_reduce.hpp"

#include <vector>

namespace dem {

using Range = Kokkos::RangePolicy<ExecSpace>;

namespace {
// Overlap r_i + r_j - |l| of pair k.
KOKKOS_INLINE_FUNCTION real pair_overlap(int k, const View1<int>& pi, const View1<int>& pj, const View2<real>& s,
                                         const View1<real>& r, const Mat2& h) {
  const int i = pi(k), j = pj(k);
  const Vec2 l = h * min_image(Vec2{s(j, 0) - s(i, 0), s(j, 1) - s(i, 1)});
  return r(i) + r(j) - norm(l);
}
}  // namespace

Energies energies(const Particles& p, const NeighborList& nl, const Cell& cell, const ContactParams& c) {
  Energies e;
  const Mat2 h = cell.h;
  auto v = p.v; auto r = p.radius; auto om = p.omega;
  const DiskMaterial mat = p.material;
  const auto kin = ordered_sum<Sums<2>>("dem::kinetic_energy", p.n, KOKKOS_LAMBDA(int i, Sums<2>& acc) {
    const Vec2 vr = h * Vec2{v(i, 0), v(i, 1)};
    acc.v[0] += real(0.5) * mat.mass(r(i)) * dot(vr, vr);
    acc.v[1] += real(0.5) * mat.inertia(r(i)) * om(i) * om(i);
  });
  e.kinetic_translation = kin.v[0]; e.kinetic_rotation = kin.v[1];
  auto pi = nl.pair_i; auto pj = nl.pair_j; auto s = p.s; auto ft = nl.ft;
  const real kn = c.kn, kt = c.kt;
  e.elastic = ordered_sum<real>("dem::elastic_energy", nl.n_pairs, KOKKOS_LAMBDA(int k, real& el) {
    const real d = pair_overlap(k, pi, pj, s, r, h);
    if (d >= 0) el += real(0.5) * kn * d * d + (kt > 0 ? ft(k) * ft(k) / (2 * kt) : real(0));
  });
  return e;
}

real unbalanced_force(const Particles& p, const NeighborList& nl, const Cell& cell, const ContactParams& c) {
  auto f = p.force;
  const real fsum = ordered_sum<real>("dem::resultant_sum", p.n, KOKKOS_LAMBDA(int i, real& acc) {
    acc += sqrt(f(i, 0) * f(i, 0) + f(i, 1) * f(i, 1));
  });
  auto pi = nl.pair_i; auto pj = nl.pair_j; auto s = p.s; auto r = p.radius;
  const Mat2 h = cell.h;
  const real kn = c.kn;
  // Sum of the contact forces and number of contacts (exact in a real below 2^24).
  const auto fc = ordered_sum<Sums<2>>("dem::contact_force_sum", nl.n_pairs, KOKKOS_LAMBDA(int k, Sums<2>& acc) {
    const real d = pair_overlap(k, pi, pj, s, r, h);
    if (d >= 0) { acc.v[0] += kn * d; acc.v[1] += 1; }
  });
  const real fcsum = fc.v[0], nc = fc.v[1];
  if (nc == 0 || fcsum == 0) return 0;
  return (fsum / p.n) / (fcsum / nc);
}

real max_relative_overlap(const Particles& p, const NeighborList& nl, const Cell& cell) {
  auto pi = nl.pair_i; auto pj = nl.pair_j; auto s = p.s; auto r = p.radius;
  const Mat2 h = cell.h;
  real mx = 0;
  Kokkos::parallel_reduce("dem::max_overlap", Range(0, nl.n_pairs), KOKKOS_LAMBDA(int k, real& acc) {
    const real d = pair_overlap(k, pi, pj, s, r, h);
    acc = dem::max(acc, d / dem::min(r(pi(k)), r(pj(k))));
  }, Kokkos::Max<real>(mx));
  return mx;
}

Coordination coordination(const Particles& p, const NeighborList& nl, int min_contacts) {
  auto pi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.pair_i);
  auto pj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.pair_j);
  auto touch = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.touching);
  std::vector<int> deg(p.n, 0);
  std::vector<std::vector<int>> adj(p.n);
  Coordination out;
  for (int k = 0; k < nl.n_pairs; ++k)
    if (touch(k)) {
      ++deg[pi(k)]; ++deg[pj(k)];
      adj[pi(k)].push_back(pj(k)); adj[pj(k)].push_back(pi(k));
      ++out.contacts;
    }
  out.z = p.n ? real(2) * out.contacts / p.n : 0;
  // Peel rattlers: removing one lowers its neighbours' counts, which may make them rattlers.
  std::vector<char> removed(p.n, 0);
  std::vector<int> stack;
  for (int i = 0; i < p.n; ++i) if (deg[i] < min_contacts) { removed[i] = 1; stack.push_back(i); }
  while (!stack.empty()) {
    const int i = stack.back(); stack.pop_back();
    for (int j : adj[i])
      if (!removed[j] && --deg[j] < min_contacts) { removed[j] = 1; stack.push_back(j); }
  }
  for (char c : removed) out.rattlers += c;
  // Recount contacts between kept particles (simple and exact).
  int kept_links = 0;
  for (int k = 0; k < nl.n_pairs; ++k)
    if (touch(k) && !removed[pi(k)] && !removed[pj(k)]) ++kept_links;
  const int kept = p.n - out.rattlers;
  out.z_no_rattlers = kept > 0 ? real(2) * kept_links / kept : 0;
  return out;
}

}  // namespace dem
