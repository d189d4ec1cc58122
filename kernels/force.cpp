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

// Pairs per work item: on the host a block of pairs runs as one SIMD loop (the law is
// branch-free) whose per-pair stress terms are then summed in list order, so that the
// sums are those of a plain loop over the pairs; on a GPU one pair per thread.
constexpr int kPairBlock = Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible ? 64 : 1;

// Pass 1 over the pairs: contact law, history update, contact stress; fij(k) is the
// force on pair_j(k).
template <class M>
PairSums pair_pass(const ContactParams& c, Particles& p, NeighborList& nl, const Cell& cell, real dt) {
  const Mat2 h = cell.h, hd = cell.hd;
  auto s_ = p.s; auto v_ = p.v; auto r_ = p.radius; auto m_ = p.mass; auto omega_ = p.omega;
  auto pi_ = nl.pair_i; auto pj_ = nl.pair_j; auto ft_ = nl.ft; auto coh_ = nl.cohesive;
  auto touching_ = nl.touching; auto fij_ = nl.fij;
  const int np = nl.n_pairs;
  constexpr int B = kPairBlock;
  PairSums sums;
  Kokkos::parallel_reduce(kernel_name(M::friction, M::cohesion), Kokkos::RangePolicy<ExecSpace>(0, (np + B - 1) / B),
                          KOKKOS_LAMBDA(int blk, PairSums& acc) {
    const int k0 = blk * B, nk = dem::min(B, np - k0);
    real st0[B], st1[B], st2[B], st3[B], fel[B];
    int flags[B];  // bit 0: touching, 1: cohesive, 2: bond broken
    const auto s = raw(s_), v = raw(v_), fij = raw(fij_);
    const real *r = raw(r_), *m = raw(m_), *omega = raw(omega_);
    const int *pi = raw(pi_), *pj = raw(pj_);
    real* ft = raw(ft_);
    int *coh = raw(coh_), *touching = raw(touching_);
    // Everything the loop reads as locals (pointers, parameters), so that the compiler
    // sees loop invariants and vectorises.
    const ContactParams cp = c;
    const Mat2 hl = h, hdl = hd;
    const real dtl = dt;
    DEM_SIMD
    for (int q = 0; q < nk; ++q) {
      const int k = k0 + q;
      const int i = pi[k], j = pj[k];
      const Vec2 ds = min_image(Vec2{s(j, 0) - s(i, 0), s(j, 1) - s(i, 1)});
      PairKinematics kin;
      kin.l = hl * ds;
      kin.ldot = hdl * ds + hl * Vec2{v(j, 0) - v(i, 0), v(j, 1) - v(i, 1)};
      kin.wr = M::rotation ? omega[i] * r[i] + omega[j] * r[j] : real(0);
      const real meff = M::damping ? m[i] * m[j] / (m[i] + m[j]) : real(0);
      const bool was_cohesive = M::cohesion & (coh[k] != 0);
      const PairForce f = contact_force<M>(cp, kin, r[i] + r[j], meff, M::friction ? ft[k] : real(0),
                                           was_cohesive, dtl);
      if (M::cohesion) coh[k] = int(f.cohesive);
      if (M::friction) ft[k] = f.ft;
      touching[k] = int(f.touching);
      fij(k, 0) = f.f.x; fij(k, 1) = f.f.y;
      // f is zero for an open pair: its terms add nothing.
      st0[q] = f.f.x * kin.l.x; st1[q] = f.f.x * kin.l.y;
      st2[q] = f.f.y * kin.l.x; st3[q] = f.f.y * kin.l.y;
      fel[q] = f.fel;
      flags[q] = int(f.touching) | int(f.cohesive) << 1 | int(was_cohesive & !f.cohesive) << 2;
    }
    for (int q = 0; q < nk; ++q) {
      acc.st[0] += st0[q]; acc.st[1] += st1[q]; acc.st[2] += st2[q]; acc.st[3] += st3[q];
      acc.fn += fel[q];
      acc.contacts += flags[q] & 1; acc.cohesive += (flags[q] >> 1) & 1; acc.broken += (flags[q] >> 2) & 1;
    }
  }, sums);
  return sums;
}

// Pass 2, per particle: force and torque from the pairs of i as first member (minus)
// and as second member (transpose list, ascending pair order), handed to
// finish(i, fx, fy, torque); and the kinetic stress.
template <class M, class Finish>
Sum2x2 gather_pass(const char* name, Particles& p, const NeighborList& nl, const Cell& cell, const Finish& finish) {
  const Mat2 h = cell.h;
  auto offs = nl.offsets; auto toffs = nl.t_offsets; auto tp = nl.t_pairs; auto fij = nl.fij; auto ft = nl.ft;
  auto r = p.radius; auto v = p.v; auto m = p.mass;
  constexpr bool with_torque = M::friction && M::rotation;
  Sum2x2 kinetic;
  Kokkos::parallel_reduce(name, Kokkos::RangePolicy<ExecSpace>(0, p.n), KOKKOS_LAMBDA(int i, Sum2x2& acc) {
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
    const Vec2 vr = h * Vec2{v(i, 0), v(i, 1)};
    acc.m[0] += m(i) * vr.x * vr.x; acc.m[1] += m(i) * vr.x * vr.y;
    acc.m[2] += m(i) * vr.y * vr.x; acc.m[3] += m(i) * vr.y * vr.y;
    finish(i, fx, fy, with_torque ? -r(i) * ftsum : real(0));
  }, kinetic);
  return kinetic;
}

struct StoreForce {
  View2<real> force;
  View1<real> torque;
  KOKKOS_INLINE_FUNCTION void operator()(int i, real fx, real fy, real tq) const {
    force(i, 0) = fx; force(i, 1) = fy; torque(i) = tq;
  }
};

ForceResult result(const PairSums& sums, const Sum2x2& kinetic, const Cell& cell) {
  const real ia = real(1) / cell.area();
  ForceResult res;
  res.stress_contact = {sums.st[0] * ia, sums.st[1] * ia, sums.st[2] * ia, sums.st[3] * ia};
  res.stress_kinetic = {kinetic.m[0] * ia, kinetic.m[1] * ia, kinetic.m[2] * ia, kinetic.m[3] * ia};
  res.contacts = sums.contacts; res.cohesive = sums.cohesive; res.broken = sums.broken;
  res.fn_sum = sums.fn;
  return res;
}

template <class M>
ForceResult compute(const ContactParams& c, Particles& p, NeighborList& nl, const Cell& cell, real dt) {
  const PairSums sums = pair_pass<M>(c, p, nl, cell, dt);
  const Sum2x2 kinetic = gather_pass<M>("dem::force_gather", p, nl, cell, StoreForce{p.force, p.torque});
  return result(sums, kinetic, cell);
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
