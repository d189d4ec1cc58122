// Time integration of particles and cell. Equation of motion in reduced space:
// sddot = h^-1 F / m (the terms -h^-1 (hddot s + 2 hdot sdot) are dropped, as is usual
// for quasi-static straining: particles follow the cell affinely).
//
// Gear 4-value predictor-corrector (SPEC coefficients 1/6, 5/6, 1, 1/3 on the scaled
// derivatives), stored here unscaled: x, x', x'', x'''.
// Velocity Verlet: kick-drift before the force evaluation, kick after it.
#pragma once
#include "cell.hpp"
#include "block_reduce.hpp"
#include "particles.hpp"

namespace dem {

enum class Integrator { Gear, Verlet };

// Before the force evaluation. Returns the largest squared displacement since the last
// neighbour build, measured in the cell of that build, |h_ref (s - s_ref)|^2 (the
// particles' prediction does not depend on the cell, so it can run before the cell's),
// so the rebuild check needs no pass of its own.
real advance_particles(Integrator scheme, Particles& p, real dt, bool rotation, const Mat2& h_ref);
void advance_cell(Integrator scheme, Cell& cell, real dt);
// After the force evaluation (p.force, p.torque and the measured stress are current).
void complete_particles(Integrator scheme, Particles& p, const Cell& cell, real dt, bool rotation);
void complete_cell(Integrator scheme, Cell& cell, const Mat2& stress, real dt);

// Gear on one scalar with unscaled derivatives x0..x3.
struct Gear {
  static constexpr real c0 = real(1) / 6, c1 = real(5) / 6, c3 = real(1) / 3;
  KOKKOS_INLINE_FUNCTION static void predict(real& x0, real& x1, real& x2, real x3, real dt) {
    x0 += dt * (x1 + dt * (x2 / 2 + dt * x3 / 6));
    x1 += dt * (x2 + dt * x3 / 2);
    x2 += dt * x3;
  }
  // acc: the acceleration evaluated at the predicted state.
  KOKKOS_INLINE_FUNCTION static void correct(real& x0, real& x1, real& x2, real& x3, real acc, real dt) {
    const real d = acc - x2;             // dt^2/2 * d is the scaled correction
    x0 += c0 * dt * dt / 2 * d;
    x1 += c1 * dt / 2 * d;
    x2 = acc;
    x3 += 3 * c3 / dt * d;
  }
};

// advance_particles on particles i0 .. i0 + ni - 1 (one SIMD loop on the host); returns
// their largest squared displacement since the build.
struct ParticlePredictor {
  bool gear, rotation;
  real dt;
  Mat2 h_ref;
  View2<real> s, v, a, b, sr;
  View1<real> th, om, al, al3;
  ParticlePredictor(Integrator scheme, const Particles& p, real dt, bool rotation, const Mat2& h_ref);

  KOKKOS_INLINE_FUNCTION real block(int i0, int ni) const {
    const auto s_ = raw(s), sr_ = raw(sr);
    real *sp = s.data(), *vp = v.data(), *ap = a.data(), *bp = b.data();
    real *th_ = raw(th), *om_ = raw(om), *al_ = raw(al), *al3_ = raw(al3);
    const Mat2 hl = h_ref;
    const real dtl = dt;
    if (gear) {
      for_each_component(i0, ni, s_.stride, [&](int e, int) { Gear::predict(sp[e], vp[e], ap[e], bp[e], dtl); });
      if (rotation) {
        DEM_SIMD
        for (int i = i0; i < i0 + ni; ++i) Gear::predict(th_[i], om_[i], al_[i], al3_[i], dtl);
      }
    } else {
      for_each_component(i0, ni, s_.stride, [&](int e, int) {
        vp[e] += dtl / 2 * ap[e];
        sp[e] += dtl * vp[e];
      });
      if (rotation) {
        DEM_SIMD
        for (int i = i0; i < i0 + ni; ++i) {
          om_[i] += dtl / 2 * al_[i];
          th_[i] += dtl * om_[i];
        }
      }
    }
    real u2[kLoopBlock];
    DEM_SIMD
    for (int q = 0; q < ni; ++q) {
      const int i = i0 + q;
      u2[q] = displacement2(hl, Vec2{s_(i, 0), s_(i, 1)}, Vec2{sr_(i, 0), sr_(i, 1)});
    }
    return lane_max<kLoopBlock>(u2, ni);
  }
};

// The particle half of complete_particles (Gear corrector, or Verlet's second kick) on
// particles i0 .. i0 + ni - 1, from p.force and p.torque: one SIMD loop on the host.
struct ParticleCorrector {
  bool gear, rotation;
  real dt;
  Mat2 hi;  // h^-1 of the cell the forces were evaluated in
  View2<real> s, v, a, b, f;
  View1<real> th, om, al, al3, tq, r;
  DiskMaterial mat;
  ParticleCorrector(Integrator scheme, const Particles& p, const Cell& cell, real dt, bool rotation);

  KOKKOS_INLINE_FUNCTION void block(int i0, int ni) const {
    const auto f_ = raw(f);
    real *sp = s.data(), *vp = v.data(), *ap = a.data(), *bp = b.data();
    real *th_ = raw(th), *om_ = raw(om), *al_ = raw(al), *al3_ = raw(al3);
    const real *tq_ = raw(tq), *r_ = raw(r);
    const DiskMaterial matl = mat;
    const Mat2 hil = hi;
    const real dtl = dt;
    real acc[2 * kLoopBlock];  // reduced-space accelerations, components interleaved
    DEM_SIMD
    for (int q = 0; q < ni; ++q) {
      const int i = i0 + q;
      const Vec2 ai = (real(1) / matl.mass(r_[i])) * (hil * Vec2{f_(i, 0), f_(i, 1)});
      acc[2 * q] = ai.x; acc[2 * q + 1] = ai.y;
    }
    if (gear) {
      for_each_component(i0, ni, f_.stride, [&](int e, int l) { Gear::correct(sp[e], vp[e], ap[e], bp[e], acc[l], dtl); });
      if (rotation) {
        DEM_SIMD
        for (int i = i0; i < i0 + ni; ++i) Gear::correct(th_[i], om_[i], al_[i], al3_[i], tq_[i] / matl.inertia(r_[i]), dtl);
      }
    } else {
      for_each_component(i0, ni, f_.stride, [&](int e, int l) {
        ap[e] = acc[l];
        vp[e] += dtl / 2 * acc[l];
      });
      if (rotation) {
        DEM_SIMD
        for (int i = i0; i < i0 + ni; ++i) {
          al_[i] = tq_[i] / matl.inertia(r_[i]);
          om_[i] += dtl / 2 * al_[i];
        }
      }
    }
  }
};

}  // namespace dem
