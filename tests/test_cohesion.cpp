// Cohesive bond of a single pair (SPEC: f_n = kn delta - F0 while the bond holds; lost
// for good when the contact opens; a contact formed later is never cohesive).
//
// Bonded, damped and at rest, the pair settles where kn delta = F0: delta_eq = F0 / kn.
// Pulled apart faster than the bond can hold, it opens (one broken bond); pushed back
// together, the new contact is purely repulsive: the pair bounces off (restitution
// exp(-zeta pi / sqrt(1 - zeta^2)) < 1 but > 0) and separates instead of sticking.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

struct PairGeometry {
  double delta = 0, vn = 0;  // overlap, relative normal velocity (> 0 separating)
};

PairGeometry geometry(const Simulation& sim) {
  const Snapshot sn = snapshot(sim.p, sim.cell.h);
  const Vec2 l = branch(sim.cell.h, sn.s[0], sn.s[1]);
  const double d = norm(l);
  const Vec2 n = (real(1) / real(d)) * l;
  return {sn.radius[0] + sn.radius[1] - d, dot(sim.cell.h * (sn.v[1] - sn.v[0]), n)};
}

void set_velocities(Simulation& sim, Vec2 v0, Vec2 v1) {
  const Mat2 hi = sim.cell.h.inverse();
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.v);
  auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.gid);
  for (int i = 0; i < 2; ++i) {
    const Vec2 s = hi * (gid(i) == 0 ? v0 : v1);
    v(i, 0) = s.x; v(i, 1) = s.y;
  }
  Kokkos::deep_copy(sim.p.v, v);
}

TEST(Cohesion, SettleBreakAndNoRebonding) {
  const double r0 = 0.45, r1 = 0.55, angle = 0.4;
  const Vec2 n = vec(std::cos(angle), std::sin(angle));
  const double touch_overlap = 1e-6, touch = r0 + r1 - touch_overlap;  // just touching (delta >= 0)
  std::vector<Disk> d(2);
  d[0] = {9.0, 9.0, r0};
  d[1] = {9.0 + touch * n.x, 9.0 + touch * n.y, r1};
  Simulation sim = make_sim({20, 0, 0, 20}, d);
  sim.contact.f0 = 1;
  sim.contact.zeta = 0.3;
  sim.contact.mu = 0.5;
  sim.model = dem::ModelFlags::all();
  sim.initialize();
  ASSERT_EQ(sim.make_contacts_cohesive(), 1);
  sim.initialize();  // accelerations consistent with the bond
  sim.dt = sim.contact_time() / 200;

  // 1. Settling: damped oscillation about delta_eq, decay rate zeta omega0.
  const double m0 = disk_mass(r0), m1 = disk_mass(r1), meff = m0 * m1 / (m0 + m1);
  const double w0 = std::sqrt(sim.contact.kn / meff);
  const double delta_eq = sim.contact.f0 / sim.contact.kn;
  const double t_settle = 12 / (sim.contact.zeta * w0);  // amplitude e^-12 of the initial one
  sim.run(long(t_settle / sim.dt));
  PairGeometry g = geometry(sim);
  // Bound on what is left of the oscillation: from delta(0) = delta0 at rest,
  //   delta(t) - delta_eq = (delta0 - delta_eq) e^(-zeta w0 t) (cos wd t + zeta / sqrt(1 -
  //   zeta^2) sin wd t),  wd = w0 sqrt(1 - zeta^2),
  // whose modulus is at most |delta0 - delta_eq| e^(-zeta w0 t) / sqrt(1 - zeta^2)
  // (6.4e-6 delta_eq at zeta w0 t = 12). The discrete equilibrium is exactly kn delta = F0
  // (a fixed point of the scheme: zero force at rest), and Gear's decay rate at
  // w0 dt = 0.014 differs from zeta w0 by a relative O((w0 dt)^5) < 1e-9 per unit time:
  // 1 % on top of the envelope covers it, and round-off in the 20 <d> cell (|h| eps = 4e-15
  // in delta, 4e-12 relative) is far below. The bound is below the 1e-4 asked of it: a
  // damper missing or with the wrong sign, or a cohesive force other than F0 (e.g. F0 / 2 or
  // 2 F0, moving the equilibrium), miss it by orders of magnitude.
  const double delta0 = touch_overlap;
  const double envelope = std::abs(delta0 - delta_eq) * std::exp(-double(sim.contact.zeta) * w0 * sim.time) /
                          std::sqrt(1 - double(sim.contact.zeta * sim.contact.zeta));
  const double bound = 1.01 * envelope + 1e-12 * delta_eq;
  std::printf("[cohesion] settled overlap %.10e, F0/kn = %.10e, rel err %.3e (bound %.3e, t = %.4f)\n", g.delta,
              delta_eq, std::abs(g.delta / delta_eq - 1), bound / delta_eq, double(sim.time));
  EXPECT_LT(bound, 1e-4 * delta_eq);
  EXPECT_NEAR(g.delta, delta_eq, bound);
  EXPECT_EQ(sim.last.cohesive, 1);
  EXPECT_EQ(sim.bonds_broken, 0);

  // 2. Pull apart: relative speed 1, kinetic energy m_eff / 2 far above the bond's
  // well depth F0^2 / (2 kn) = 5e-4.
  set_velocities(sim, -0.5 * n, 0.5 * n);
  long k = 0;
  while (geometry(sim).delta >= 0 && k++ < 100000) sim.step();
  sim.run(5);
  EXPECT_EQ(sim.bonds_broken, 1);
  EXPECT_EQ(sim.last.cohesive, 0);
  EXPECT_EQ(sim.last.contacts, 0);
  const PairState open = pair_state(sim.nl, sim.p, 0, 1);
  if (open.found) {
    EXPECT_EQ(open.cohesive, 0);
  }

  // 3. Push back together: a new, non-cohesive contact; the pair bounces.
  g = geometry(sim);
  ASSERT_GT(g.vn, 0);
  const double v_in = 0.3;
  set_velocities(sim, 0.5 * v_in * n, -0.5 * v_in * n);
  bool touched = false;
  int max_cohesive = 0;
  for (k = 0; k < 20000; ++k) {
    sim.step();
    touched = touched || sim.last.contacts > 0;
    max_cohesive = std::max(max_cohesive, sim.last.cohesive);
    if (touched && sim.last.contacts == 0) break;
  }
  sim.run(5);
  EXPECT_TRUE(touched);
  EXPECT_EQ(max_cohesive, 0) << "a re-formed contact became cohesive";
  g = geometry(sim);
  EXPECT_LT(g.delta, 0) << "the pair stuck together";
  // It separates at the restitution of a purely repulsive damped contact.
  const double z = sim.contact.zeta, e = std::exp(-z * kPi / std::sqrt(1 - z * z));
  std::printf("[cohesion] re-formed contact: restitution %.6f, non-cohesive exact %.6f\n", g.vn / v_in, e);
  EXPECT_NEAR(g.vn / v_in, e, 0.01 * e);
  EXPECT_EQ(sim.bonds_broken, 1);
}

// A bond also breaks when the particles are moved apart by hand (the contact opens
// between two force evaluations), and the broken count is per bond, not per step.
TEST(Cohesion, BondLostWhenMovedApart) {
  std::vector<Disk> d(2);
  d[0] = {5.0, 5.0, 0.5};
  d[1] = {5.0 + 0.999, 5.0, 0.5};
  Simulation sim = make_sim({20, 0, 0, 20}, d);
  sim.contact.f0 = 1;
  sim.contact.zeta = 0.1;
  sim.model = dem::ModelFlags::all();
  sim.initialize();
  ASSERT_EQ(sim.make_contacts_cohesive(), 1);
  sim.initialize();
  sim.dt = sim.contact_time() / 100;
  sim.run(10);
  EXPECT_EQ(sim.last.cohesive, 1);
  // Move gid 1 out by 0.01 (beyond the overlap, within the skin): the bond opens.
  auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.s);
  auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.gid);
  for (int i = 0; i < 2; ++i)
    if (gid(i) == 1) s(i, 0) += 0.01 / 20;
  Kokkos::deep_copy(sim.p.s, s);
  sim.run(3);
  EXPECT_EQ(sim.bonds_broken, 1);
  EXPECT_EQ(sim.last.cohesive, 0);
  // Moved back into the same overlap as before: touching again, but not cohesive.
  s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.s);
  gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.gid);
  const Snapshot sn = snapshot(sim.p, sim.cell.h);
  const double target = 0.999 / 20;
  for (int i = 0; i < 2; ++i)
    if (gid(i) == 1) {
      s(i, 0) = sn.s[0].x + target;
      s(i, 1) = sn.s[0].y;
    }
  Kokkos::deep_copy(sim.p.s, s);
  sim.step();
  EXPECT_EQ(sim.last.contacts, 1);
  EXPECT_EQ(sim.last.cohesive, 0);
  EXPECT_EQ(sim.bonds_broken, 1);
}

}  // namespace
