#include "force.hpp"

namespace dem {

namespace {

struct PairSums {
  real st[4] = {0, 0, 0, 0};
  int contacts = 0, cohesive = 0, broken = 0;
  real fn = 0;
  KOKKOS_INLINE_FUNCTION PairSums& operator+=(const PairSums& o) {
    for (int k = 0; k < 4; ++k) st[k] += o.st[k];
    contacts += o.contacts; cohesive += o.cohesive; broken += o.broken; fn += o.fn;
    return *this;
  }
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile PairSums& o) volatile {
    for (int k = 0; k < 4; ++k) st[k] += o.st[k];
    contacts += o.contacts; cohesive += o.cohesive; broken += o.broken; fn += o.fn;
  }
};

constexpr const char* kernel_name(bool f, bool c) {
  return c ? (f ? "dem::force_cohesive_frictional" : "dem::force_cohesive")
           : (f ? "dem::force_frictional" : "dem::force_frictionless");
}

template <class M>
ForceResult compute(const ContactParams& c, Particles& p, NeighborList& nl, const Cell& cell, real dt) {
  const Mat2 h = cell.h, hd = cell.hd;
  auto s = p.s; auto v = p.v; auto r = p.radius; auto m = p.mass; auto omega = p.omega;
  auto pi = nl.pair_i; auto pj = nl.pair_j; auto ft = nl.ft; auto coh = nl.cohesive;
  auto touching = nl.touching; auto fij = nl.fij;

  PairSums sums;
  Kokkos::parallel_reduce(kernel_name(M::friction, M::cohesion), Kokkos::RangePolicy<ExecSpace>(0, nl.n_pairs),
                          KOKKOS_LAMBDA(int k, PairSums& acc) {
    const int i = pi(k), j = pj(k);
    const Vec2 ds = min_image(Vec2{s(j, 0) - s(i, 0), s(j, 1) - s(i, 1)});
    PairKinematics kin;
    kin.l = h * ds;
    kin.ldot = hd * ds + h * Vec2{v(j, 0) - v(i, 0), v(j, 1) - v(i, 1)};
    kin.wr = M::rotation ? omega(i) * r(i) + omega(j) * r(j) : real(0);
    const real meff = m(i) * m(j) / (m(i) + m(j));
    const PairForce f = contact_force<M>(c, kin, r(i) + r(j), meff, M::friction ? ft(k) : real(0),
                                         M::cohesion && coh(k) != 0, dt);
    if (M::cohesion && coh(k) != 0 && !f.cohesive) acc.broken += 1;
    if (M::cohesion) coh(k) = f.cohesive ? 1 : 0;
    if (M::friction) ft(k) = f.ft;
    touching(k) = f.touching ? 1 : 0;
    fij(k, 0) = f.f.x; fij(k, 1) = f.f.y;
    if (f.touching) {
      acc.st[0] += f.f.x * kin.l.x; acc.st[1] += f.f.x * kin.l.y;
      acc.st[2] += f.f.y * kin.l.x; acc.st[3] += f.f.y * kin.l.y;
      acc.contacts += 1;
      acc.cohesive += f.cohesive ? 1 : 0;
      acc.fn += f.fel;
    }
  }, sums);

  auto offs = nl.offsets; auto toffs = nl.t_offsets; auto tp = nl.t_pairs;
  auto force = p.force; auto torque = p.torque;
  constexpr bool with_torque = M::friction && M::rotation;
  Sum2x2 kinetic;
  Kokkos::parallel_reduce("dem::force_gather", Kokkos::RangePolicy<ExecSpace>(0, p.n),
                          KOKKOS_LAMBDA(int i, Sum2x2& acc) {
    real fx = 0, fy = 0, ftsum = 0;
    for (int k = offs(i); k < offs(i + 1); ++k) {
      fx -= fij(k, 0); fy -= fij(k, 1);
      if (with_torque) ftsum += ft(k);
    }
    for (int q = toffs(i); q < toffs(i + 1); ++q) {
      const int k = tp(q);
      fx += fij(k, 0); fy += fij(k, 1);
      if (with_torque) ftsum += ft(k);
    }
    force(i, 0) = fx; force(i, 1) = fy;
    if (with_torque) torque(i) = -r(i) * ftsum;
    const Vec2 vr = h * Vec2{v(i, 0), v(i, 1)};
    acc.m[0] += m(i) * vr.x * vr.x; acc.m[1] += m(i) * vr.x * vr.y;
    acc.m[2] += m(i) * vr.y * vr.x; acc.m[3] += m(i) * vr.y * vr.y;
  }, kinetic);
  if (!with_torque) Kokkos::deep_copy(torque, real(0));

  const real ia = real(1) / cell.area();
  ForceResult res;
  res.stress_contact = {sums.st[0] * ia, sums.st[1] * ia, sums.st[2] * ia, sums.st[3] * ia};
  res.stress_kinetic = {kinetic.m[0] * ia, kinetic.m[1] * ia, kinetic.m[2] * ia, kinetic.m[3] * ia};
  res.contacts = sums.contacts; res.cohesive = sums.cohesive; res.broken = sums.broken;
  res.fn_sum = sums.fn;
  return res;
}

template <bool F, bool C, bool R>
ForceResult dispatch_damping(const ModelFlags& fl, const ContactParams& c, Particles& p, NeighborList& nl,
                             const Cell& cell, real dt) {
  return fl.damping ? compute<Model<F, C, R, true>>(c, p, nl, cell, dt)
                    : compute<Model<F, C, R, false>>(c, p, nl, cell, dt);
}
template <bool F, bool C>
ForceResult dispatch_rotation(const ModelFlags& fl, const ContactParams& c, Particles& p, NeighborList& nl,
                              const Cell& cell, real dt) {
  // Without friction nothing produces a torque: the rotation flag changes nothing here.
  return (F && fl.rotation) ? dispatch_damping<F, C, true>(fl, c, p, nl, cell, dt)
                            : dispatch_damping<F, C, false>(fl, c, p, nl, cell, dt);
}
template <bool F>
ForceResult dispatch_cohesion(const ModelFlags& fl, const ContactParams& c, Particles& p, NeighborList& nl,
                              const Cell& cell, real dt) {
  return fl.cohesion ? dispatch_rotation<F, true>(fl, c, p, nl, cell, dt)
                     : dispatch_rotation<F, false>(fl, c, p, nl, cell, dt);
}

}  // namespace

ForceResult compute_forces(const ModelFlags& fl, const ContactParams& c, Particles& p, NeighborList& nl,
                           const Cell& cell, real dt) {
  return fl.friction ? dispatch_cohesion<true>(fl, c, p, nl, cell, dt)
                     : dispatch_cohesion<false>(fl, c, p, nl, cell, dt);
}

}  // namespace dem
