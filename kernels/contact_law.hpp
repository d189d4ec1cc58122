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
  Vec2 f;        // force on j (the force on i is -f)
  real ft = 0;   // updated tangential spring
  real fel = 0;  // elastic normal force kn delta
  bool touching = false;
  bool cohesive = false;
};

// r: sum of radii; damping_scale: sqrt(kn meff), meff the reduced mass; ft, cohesive:
// history at the start of the step.
// Written without branches (selects only), so that a SIMD loop over pairs can inline
// it; an open pair (delta < 0 or d = 0) gets the all-zero result.
template <class M>
KOKKOS_INLINE_FUNCTION PairForce contact_force(const ContactParams& c, const PairKinematics k, real rsum,
                                               real damping_scale, real ft, bool cohesive, real dt) {
  PairForce out;
  const real d = norm(k.l);
  const real delta = rsum - d;
  const bool touching = !(delta < 0) & !(d == 0);  // open: any bond is lost, the spring is reset
  const bool bonded = M::cohesion & cohesive;
  const Vec2 n = (real(1) / (touching ? d : real(1))) * k.l;
  const real fel = c.kn * delta;
  real fn = fel;
  if (M::cohesion) fn = bonded ? fn - c.f0 : fn;
  if (M::damping) fn -= real(2) * c.zeta * damping_scale * dot(k.ldot, n);
  Vec2 f = fn * n;
  if (M::friction) {
    const Vec2 t = perp(n);
    real vt = dot(k.ldot, t);
    if (M::rotation) vt -= k.wr;
    real fs = ft - c.kt * vt * dt;
    const real limit = c.mu * fel;
    fs = fs > limit ? limit : fs;
    fs = fs < -limit ? -limit : fs;
    out.ft = touching ? fs : real(0);
    f = fn * n + fs * t;
  }
  out.f.x = touching ? f.x : real(0);
  out.f.y = touching ? f.y : real(0);
  out.fel = touching ? fel : real(0);
  out.touching = touching;
  out.cohesive = touching & bonded;
  return out;
}

}  // namespace dem
