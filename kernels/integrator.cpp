#include "integrator.hpp"

#include <cmath>

namespace dem {

using Range = Kokkos::RangePolicy<ExecSpace>;

// Both particle passes run over blocks of kLoopBlock particles, each block one loop the
// host compiler vectorises (DEM_SIMD); per particle the arithmetic is that of a plain
// loop, so the results are the same.
real advance_particles(Integrator scheme, Particles& p, real dt, bool rotation, const Mat2& h_ref) {
  const ParticlePredictor pred(scheme, p, dt, rotation, h_ref);
  const int n = p.n;
  constexpr int B = kLoopBlock;
  real d2max = 0;
  Kokkos::parallel_reduce(scheme == Integrator::Gear ? "dem::gear_predict" : "dem::verlet_kick_drift",
                          Range(0, (n + B - 1) / B), KOKKOS_LAMBDA(int blk, real& m) {
    const int i0 = blk * B;
    m = dem::max(m, pred.block(i0, dem::min(B, n - i0)));
  }, Kokkos::Max<real>(d2max));
  return d2max;
}

void complete_particles(Integrator scheme, Particles& p, const Cell& cell, real dt, bool rotation) {
  const ParticleCorrector corr(scheme, p, cell, dt, rotation);
  const int n = p.n;
  constexpr int B = kLoopBlock;
  Kokkos::parallel_for(scheme == Integrator::Gear ? "dem::gear_correct" : "dem::verlet_kick",
                       Range(0, (n + B - 1) / B), KOKKOS_LAMBDA(int blk) {
    const int i0 = blk * B;
    corr.block(i0, dem::min(B, n - i0));
  });
}

ParticlePredictor::ParticlePredictor(Integrator scheme, const Particles& p, real dt_, bool rotation_,
                                     const Mat2& h_ref_)
    : gear(scheme == Integrator::Gear), rotation(rotation_), dt(dt_), h_ref(h_ref_),
      s(p.s), v(p.v), a(p.a), b(p.b), sr(p.s_ref), th(p.theta), om(p.omega), al(p.alpha), al3(p.alpha3) {}

ParticleCorrector::ParticleCorrector(Integrator scheme, const Particles& p, const Cell& cell, real dt_, bool rotation_)
    : gear(scheme == Integrator::Gear), rotation(rotation_), dt(dt_), hi(cell.h.inverse()),
      s(p.s), v(p.v), a(p.a), b(p.b), f(p.force), th(p.theta), om(p.omega), al(p.alpha), al3(p.alpha3),
      tq(p.torque), r(p.radius), mat(p.material) {}

void advance_cell(Integrator scheme, Cell& c, real dt) {
  c.apply_rates();
  for (int k = 0; k < 4; ++k) {
    real& x0 = comp(c.h, k); real& x1 = comp(c.hd, k); real& x2 = comp(c.hdd, k);
    if (scheme == Integrator::Gear) {
      Gear::predict(x0, x1, x2, comp(c.hddd, k), dt);
    } else {
      x1 += dt / 2 * x2;
      x0 += dt * x1;
    }
  }
}
void complete_cell(Integrator scheme, Cell& c, const Mat2& stress, real dt) {
  const Mat2 acc = c.acceleration(stress);
  for (int k = 0; k < 4; ++k) {
    if (!c.stress_controlled(k)) continue;
    real& x0 = comp(c.h, k); real& x1 = comp(c.hd, k); real& x2 = comp(c.hdd, k);
    if (scheme == Integrator::Gear) {
      Gear::correct(x0, x1, x2, comp(c.hddd, k), comp(acc, k), dt);
    } else {
      x2 = comp(acc, k);
      x1 += dt / 2 * x2;
    }
    if (c.max_strain_rate > 0) {
      const real lim = c.max_strain_rate * std::abs(k % 2 == 0 ? c.h.xx : c.h.yy);
      x1 = dem::max(-lim, dem::min(lim, x1));
    }
  }
}

}  // namespace dem
