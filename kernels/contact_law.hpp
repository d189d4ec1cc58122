// The cohesive-frictional contact law of SPEC.md for one pair, as a device function.
// The model's features are compile-time flags so that a stage that does not need
// friction, cohesion, rotation or damping runs a kernel without that code.
#pragma once
#include "types.hpp"

namespace dem {

struct ContactParams {
  real kn = 1000;    // normal stiffness
  real kt = 1000;    // tangential stiffness
  real mu = 0;       // Coulomb friction on the elastic normal force
  real f0 = 0;       // cohesive force while a bond holds
  real zeta = 0;     // viscous normal damping ratio
};

template <bool Friction, bool Cohesion, bool Rotation, bool Damping>
struct Model {
  static constexpr bool friction = Friction, cohesion = Cohesion, rotation = Rotation,
                        damping = Damping;
};

// Kinematics of one pair seen from i: branch l = h ds from i to j, and relative
// velocity of j's centre including the cell-rate term hdot ds.
struct PairKinematics {
  Vec2 l, ldot;
  real wr;  // omega_i r_i + omega_j r_j (rotation part of the tangential slip rate)
};

struct PairForce {
  Vec2c f;        // force on j (the force on i is -f)
  creal ft = 0;   // updated tangential spring
  creal fel = 0;  // elastic normal force kn delta
  bool touching = false;
  bool cohesive = false;
};

// r: sum of radii; damping_scale: sqrt(kn meff), meff the reduced mass; ft, cohesive:
// history at the start of the step.
// Written without branches (selects only), so that a SIMD loop over pairs can inline
// it; an open pair (delta < 0 or d = 0) gets the all-zero result. The geometry (length,
// overlap, normal) in real: the overlap is a small difference of two lengths; the law in
// creal (float in the mixed build).
template <class M>
KOKKOS_INLINE_FUNCTION PairForce contact_force(const ContactParams& c, const PairKinematics k, real rsum,
                                               creal damping_scale, creal ft, bool cohesive, real dt) {
  PairForce out;
  const real d = norm(k.l);
  const real delta = rsum - d;
  const bool touching = !(delta < 0) & !(d == 0);  // open: any bond is lost, the spring is reset
  const bool bonded = M::cohesion & cohesive;
  const Vec2c n = to<creal>((real(1) / (touching ? d : real(1))) * k.l);
  const Vec2c ldot = to<creal>(k.ldot);
  const creal fel = creal(c.kn) * creal(delta);
  creal fn = fel;
  if (M::cohesion) fn = bonded ? fn - creal(c.f0) : fn;
  if (M::damping) fn -= creal(2) * creal(c.zeta) * damping_scale * dot(ldot, n);
  Vec2c f = fn * n;
  if (M::friction) {
    const Vec2c t = perp(n);
    creal vt = dot(ldot, t);
    if (M::rotation) vt -= creal(k.wr);
    creal fs = ft - creal(c.kt) * vt * creal(dt);
    const creal limit = creal(c.mu) * fel;
    fs = fs > limit ? limit : fs;
    fs = fs < -limit ? -limit : fs;
    out.ft = touching ? fs : creal(0);
    f = fn * n + fs * t;
  }
  out.f.x = touching ? f.x : creal(0);
  out.f.y = touching ? f.y : creal(0);
  out.fel = touching ? fel : creal(0);
  out.touching = touching;
  out.cohesive = touching & bonded;
  return out;
}

}  // namespace dem
