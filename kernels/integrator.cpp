#include "integrator.hpp"

#include <cmath>

namespace dem {

using Range = Kokkos::RangePolicy<ExecSpace>;

real advance_particles(Integrator scheme, Particles& p, real dt, bool rotation, const Mat2& h) {
  auto s = p.s; auto v = p.v; auto a = p.a; auto b = p.b; auto sr = p.s_ref;
  auto th = p.theta; auto om = p.omega; auto al = p.alpha; auto al3 = p.alpha3;
  const bool gear = scheme == Integrator::Gear;
  real d2max = 0;
  Kokkos::parallel_reduce(gear ? "dem::gear_predict" : "dem::verlet_kick_drift", Range(0, p.n),
                          KOKKOS_LAMBDA(int i, real& m) {
    if (gear) {
      for (int d = 0; d < 2; ++d) Gear::predict(s(i, d), v(i, d), a(i, d), b(i, d), dt);
      if (rotation) Gear::predict(th(i), om(i), al(i), al3(i), dt);
    } else {
      for (int d = 0; d < 2; ++d) {
        v(i, d) += dt / 2 * a(i, d);
        s(i, d) += dt * v(i, d);
      }
      if (rotation) {
        om(i) += dt / 2 * al(i);
        th(i) += dt * om(i);
      }
    }
    const Vec2 u = h * min_image(Vec2{s(i, 0) - sr(i, 0), s(i, 1) - sr(i, 1)});
    m = dem::max(m, dot(u, u));
  }, Kokkos::Max<real>(d2max));
  return d2max;
}

void complete_particles(Integrator scheme, Particles& p, const Cell& cell, real dt, bool rotation) {
  auto s = p.s; auto v = p.v; auto a = p.a; auto b = p.b;
  auto th = p.theta; auto om = p.omega; auto al = p.alpha; auto al3 = p.alpha3;
  auto f = p.force; auto tq = p.torque; auto m = p.mass; auto J = p.inertia;
  const Mat2 hi = cell.h.inverse();
  if (scheme == Integrator::Gear) {
    Kokkos::parallel_for("dem::gear_correct", Range(0, p.n), KOKKOS_LAMBDA(int i) {
      const Vec2 acc = (real(1) / m(i)) * (hi * Vec2{f(i, 0), f(i, 1)});
      Gear::correct(s(i, 0), v(i, 0), a(i, 0), b(i, 0), acc.x, dt);
      Gear::correct(s(i, 1), v(i, 1), a(i, 1), b(i, 1), acc.y, dt);
      if (rotation) Gear::correct(th(i), om(i), al(i), al3(i), tq(i) / J(i), dt);
    });
  } else {
    Kokkos::parallel_for("dem::verlet_kick", Range(0, p.n), KOKKOS_LAMBDA(int i) {
      const Vec2 acc = (real(1) / m(i)) * (hi * Vec2{f(i, 0), f(i, 1)});
      a(i, 0) = acc.x; a(i, 1) = acc.y;
      v(i, 0) += dt / 2 * acc.x; v(i, 1) += dt / 2 * acc.y;
      if (rotation) {
        al(i) = tq(i) / J(i);
        om(i) += dt / 2 * al(i);
      }
    });
  }
}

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
