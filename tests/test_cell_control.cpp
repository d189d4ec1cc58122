// The cell control law of kernels/cell.*, integrated by kernels/integrator.* inside
// Simulation::step():
//   m_h hddot = A (Sigma - sigma_ext) h^-T - eta hdot   (stress-controlled components)
//   hdot = rate                                         (strain-controlled components)
// A = det h, compression positive. Every test runs two disks far apart and at rest, so
// the particle stress is exactly zero (no contact, and sdot = h^-1 F / m = 0 keeps the
// fluctuating velocity, hence the kinetic stress, at zero while the cell moves): the law
// reduces to m_h hddot = -A sigma_ext h^-T - eta hdot, which has closed-form solutions.
//
// Components: h = {xx, xy, yx, yy}, columns are the cell vectors u = (xx, yx),
// v = (xy, yy). For h = [[a, b], [e, c]], D = ac - be, h^-T = [[c, -e], [-b, a]] / D and
// a symmetric sigma_ext = [[s1, t], [t, s2]]:
//   -D (sigma_ext h^-T) = [[-s1 c + t b, s1 e - t a], [-t c + s2 b, t e - s2 a]].
// (With h^-1 in place of h^-T the off-diagonal entries swap b and e: s1 b - t a, ...; the
// diagonal entries do not change, which is why (b) controls an off-diagonal component.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

const char* name(Integrator s) { return s == Integrator::Gear ? "Gear" : "Verlet"; }

// Two disks far apart at rest (no contact at any h used below).
Simulation empty_cell(const Mat2& h, Integrator scheme) {
  std::vector<Disk> d(2);
  d[0] = {0.25 * h.xx + 0.25 * h.xy, 0.25 * h.yx + 0.25 * h.yy, 0.5};
  d[1] = {0.75 * h.xx + 0.75 * h.xy, 0.75 * h.yx + 0.75 * h.yy, 0.5};
  Simulation sim = make_sim(h, d);
  sim.model = dem::ModelFlags::none().with_friction().with_rotation().with_damping();
  sim.scheme = scheme;
  return sim;
}

// (a) Damping term. yy stress-controlled, xx strain-controlled at rate 0 (h_xx fixed),
// sigma_ext.yy = s, initial hdot_yy = v0:
//   m_h hddot = D - eta hdot,  D = -A s / h_yy = -h_xx s (constant),
//   hdot(t) = v_inf + (v0 - v_inf) e^(-t/tau),   tau = m_h / eta, v_inf = D / eta,
//   h(t) = h0 + v_inf t + (v0 - v_inf) tau (1 - e^(-t/tau)).
// Gear (third order on this linear equation) is checked against it within
// (dt/tau)^3 |v0 - v_inf| tau (the error constant of the scheme on this problem is 0.34,
// computed from the same recursion on the host). Velocity Verlet evaluates the cell
// force at the half-step velocity hdot(t - dt/2) = hdot - dt/2 hddot + O(dt^2): the
// modified equation is (m_h - eta dt/2) hddot = D - eta hdot, i.e. tau -> tau - dt/2,
// a first-order error dh = -dt/2 dh/dtau with
//   dh/dtau = (v0 - v_inf) (1 - (1 + t/tau) e^(-t/tau));
// the test asserts Verlet's error equals that within 2 % (the O(dt^2) rest is
// dt/(2 tau) = 1e-3 of it). A damper with the wrong sign grows instead of decaying, a
// missing one gives h0 + v0 t + D t^2 / (2 m_h), a factor 2 doubles 1/tau: all miss by
// O(1) of the damped displacement (v0 - v_inf) tau = 0.275.
TEST(CellControl, DampedStressControlledComponentFollowsExactSolution) {
  const double m = 2, eta = 4, s = 0.05, v0 = 0.3, hxx = 20, h0 = 22, dt = 1e-3, T = 2;
  const double tau = m / eta, Dc = -hxx * s, vinf = Dc / eta;
  const long n = long(std::lround(T / dt));
  const double t = n * dt, ex = std::exp(-t / tau);
  const double h_exact = h0 + vinf * t + (v0 - vinf) * tau * (1 - ex);
  const double hd_exact = vinf + (v0 - vinf) * ex;
  for (Integrator scheme : {Integrator::Gear, Integrator::Verlet}) {
    SCOPED_TRACE(name(scheme));
    Simulation sim = empty_cell({real(hxx), 0, 0, real(h0)}, scheme);
    sim.cell.mode[3] = Control::Stress;
    sim.cell.sigma_ext.yy = real(s);
    sim.cell.mass = real(m);
    sim.cell.damping = real(eta);
    sim.cell.hd.yy = real(v0);
    sim.initialize();
    ASSERT_EQ(sim.last.contacts, 0);
    EXPECT_NEAR(sim.cell.hdd.yy, (Dc - eta * v0) / m, 1e-14);  // the law at t = 0
    sim.cell.hddd.yy = real(-eta / m * sim.cell.hdd.yy);       // exact third derivative
    sim.dt = real(dt);
    sim.run(n);
    const double err = sim.cell.h.yy - h_exact, err_v = sim.cell.hd.yy - hd_exact;
    const double scale = std::abs(v0 - vinf) * tau;
    std::printf("[cell] %s damped: h_yy %.12f (exact %.12f, err %.3e), hdot %.9f (exact %.9f)\n", name(scheme),
                double(sim.cell.h.yy), h_exact, err, double(sim.cell.hd.yy), hd_exact);
    if (scheme == Integrator::Gear) {
      EXPECT_LE(std::abs(err), std::pow(dt / tau, 3) * scale);
      EXPECT_LE(std::abs(err_v), std::pow(dt / tau, 3) * std::abs(v0 - vinf));
    } else {
      const double dh_dtau = (v0 - vinf) * (1 - (1 + t / tau) * ex);
      const double predicted = -dt / 2 * dh_dtau;
      std::printf("[cell] Verlet first-order error predicted by tau -> tau - dt/2: %.4e\n", predicted);
      EXPECT_NEAR(err, predicted, 0.02 * std::abs(predicted));
    }
    EXPECT_EQ(sim.cell.h.xx, hxx);
    EXPECT_EQ(sim.cell.h.xy, 0);
    EXPECT_EQ(sim.cell.h.yx, 0);
  }
}

// (b) Sheared cell, the h^-T factor. h = [[a, b], [e, c]] = [[18, 5], [3, 20]], xx and
// xy stress-controlled, yx and yy strain-controlled at rate 0 (e and c fixed),
// sigma_ext = diag(s1, s2), no damping. From the table above the drive on xx is
// -s1 c and on xy is s1 e: both constant, so
//   h_xx(t) = a - s1 c t^2 / (2 m_h),  h_xy(t) = b + s1 e t^2 / (2 m_h),
// which both schemes integrate exactly (constant acceleration). With h^-1 instead of
// h^-T the xy drive would be s1 b(t) (growing with b: b0 cosh(sqrt(s1 / m_h) t)); at
// t = 2, s1 / m_h = 0.1 that is h_xy = 6.03 instead of 5.60 (70 % of the displacement);
// without the factor A = det h the drives are off by a factor 1/D = 1/345.
TEST(CellControl, ShearedCellUsesInverseTranspose) {
  const double a = 18, b = 5, e = 3, c = 20, s1 = 0.3, s2 = 0.7, m = 3, dt = 1e-3;
  const long n = 2000;
  const double t = n * dt;
  for (Integrator scheme : {Integrator::Gear, Integrator::Verlet}) {
    SCOPED_TRACE(name(scheme));
    Simulation sim = empty_cell({real(a), real(b), real(e), real(c)}, scheme);
    sim.cell.mode[0] = sim.cell.mode[1] = Control::Stress;
    sim.cell.sigma_ext = {real(s1), 0, 0, real(s2)};
    sim.cell.mass = real(m);
    sim.initialize();
    ASSERT_EQ(sim.last.contacts, 0);
    EXPECT_NEAR(sim.cell.hdd.xx, -s1 * c / m, 1e-14);
    EXPECT_NEAR(sim.cell.hdd.xy, s1 * e / m, 1e-14);
    sim.dt = real(dt);
    sim.run(n);
    const double hxx = a - s1 * c * t * t / (2 * m), hxy = b + s1 * e * t * t / (2 * m);
    std::printf("[cell] %s sheared: h_xx %.12f (exact %.12f), h_xy %.12f (exact %.12f)\n", name(scheme),
                double(sim.cell.h.xx), hxx, double(sim.cell.h.xy), hxy);
    EXPECT_NEAR(sim.cell.h.xx, hxx, 1e-10 * a);
    EXPECT_NEAR(sim.cell.h.xy, hxy, 1e-10 * a);
    EXPECT_NEAR(sim.cell.hd.xy, s1 * e * t / m, 1e-10);
    EXPECT_EQ(sim.cell.h.yx, e);
    EXPECT_EQ(sim.cell.h.yy, c);
  }
}

// (c) Off-diagonal stress control. Diagonal h = diag(a, c) = diag(16, 24) with a shear
// target sigma_ext = [[0, t], [t, 0]], xy and yx stress-controlled, xx and yy strain-
// controlled at rate 0, no damping. Drives (table above, s1 = s2 = 0): xy: -t a,
// yx: -t c, both constant whatever b and e become, so
//   h_xy(t) = -t a t^2 / (2 m_h),  h_yx(t) = -t c t^2 / (2 m_h),
// exact for both schemes. A target taken from the wrong entry (sigma_ext.xx) gives no
// motion; a drive taken from the wrong component (xy from yx) swaps a and c (16 vs 24).
// Then with damping eta on both: h_xy -> the damped solution of (a) with v0 = 0,
// D = -t a (checked for Gear within (dt/tau)^3).
TEST(CellControl, ShearComponentsStressControlled) {
  const double a = 16, c = 24, ts = 0.2, m = 4, dt = 1e-3;
  const long n = 2000;
  const double t = n * dt;
  for (Integrator scheme : {Integrator::Gear, Integrator::Verlet}) {
    SCOPED_TRACE(name(scheme));
    Simulation sim = empty_cell({real(a), 0, 0, real(c)}, scheme);
    sim.cell.mode[1] = sim.cell.mode[2] = Control::Stress;
    sim.cell.sigma_ext = {0, real(ts), real(ts), 0};
    sim.cell.mass = real(m);
    sim.initialize();
    sim.dt = real(dt);
    sim.run(n);
    const double hxy = -ts * a * t * t / (2 * m), hyx = -ts * c * t * t / (2 * m);
    std::printf("[cell] %s shear control: h_xy %.12f (exact %.12f), h_yx %.12f (exact %.12f)\n", name(scheme),
                double(sim.cell.h.xy), hxy, double(sim.cell.h.yx), hyx);
    EXPECT_NEAR(sim.cell.h.xy, hxy, 1e-10 * a);
    EXPECT_NEAR(sim.cell.h.yx, hyx, 1e-10 * a);
    EXPECT_EQ(sim.cell.h.xx, a);
    EXPECT_EQ(sim.cell.h.yy, c);
  }
  // Damped: tau = m / eta, v_inf = -t a / eta, from rest.
  const double eta = 8, tau = m / eta, vinf = -ts * a / eta;
  Simulation sim = empty_cell({real(a), 0, 0, real(c)}, Integrator::Gear);
  sim.cell.mode[1] = Control::Stress;
  sim.cell.sigma_ext = {0, real(ts), real(ts), 0};
  sim.cell.mass = real(m);
  sim.cell.damping = real(eta);
  sim.initialize();
  sim.cell.hddd.xy = real(-eta / m * sim.cell.hdd.xy);
  sim.dt = real(dt);
  sim.run(n);
  const double hxy = vinf * t - vinf * tau * (1 - std::exp(-t / tau));
  std::printf("[cell] Gear damped shear control: h_xy %.12f (exact %.12f)\n", double(sim.cell.h.xy), hxy);
  EXPECT_LE(std::abs(sim.cell.h.xy - hxy), std::pow(dt / tau, 3) * std::abs(vinf) * tau);
  EXPECT_EQ(sim.cell.h.yx, 0);
}

// (d) Strain-rate cap. Both diagonal components stress-controlled under a large external
// pressure with no particle stress and no damping: unchecked, hddot_kk = -A s / h_kk
// would make the cell collapse within a time unit. With max_strain_rate = c > 0 every
// completed step must have |hdot_kk| <= c |h_kk| (h_kk of the same completed step), and
// since the drive keeps pushing, the cap is reached (|hdot_kk / h_kk| = c to round-off)
// and then held. h_xx != h_yy (20 vs 30) so that a cap computed from the other
// component's length is seen. Once both components move at the cap, h_kk shrinks as
// exp(-c t) up to O(c dt) per step: checked to 1e-3 relative over the capped stretch.
TEST(CellControl, StrainRateCapHoldsAndIsReached) {
  const double cap = 0.05, dt = 1e-3;
  for (Integrator scheme : {Integrator::Gear, Integrator::Verlet}) {
    SCOPED_TRACE(name(scheme));
    Simulation sim = empty_cell({20, 0, 0, 30}, scheme);
    sim.cell.mode[0] = sim.cell.mode[3] = Control::Stress;
    sim.cell.sigma_ext = {4, 0, 0, 4};
    sim.cell.mass = 50;
    sim.cell.max_strain_rate = real(cap);
    sim.initialize();
    sim.dt = real(dt);
    double worst = 0, first_capped_t = -1, h_at_cap[2] = {0, 0};
    long capped_steps = 0;
    for (long k = 1; k <= 3000; ++k) {
      sim.step();
      const double rx = std::abs(sim.cell.hd.xx / sim.cell.h.xx), ry = std::abs(sim.cell.hd.yy / sim.cell.h.yy);
      worst = std::max(worst, std::max(rx, ry) / cap);
      const bool capped = std::abs(rx / cap - 1) < 1e-12 && std::abs(ry / cap - 1) < 1e-12;
      if (capped) {
        ++capped_steps;
        if (first_capped_t < 0) {
          first_capped_t = sim.time;
          h_at_cap[0] = sim.cell.h.xx; h_at_cap[1] = sim.cell.h.yy;
        }
      }
      EXPECT_LT(sim.cell.hd.xx, 0);
      EXPECT_LT(sim.cell.hd.yy, 0);
    }
    std::printf("[cell] %s cap %.3f: max |hdot_kk/h_kk| / cap %.15f, both capped from t = %.3f, %ld capped steps, "
                "h %.6f %.6f\n", name(scheme), cap, worst, first_capped_t, capped_steps, double(sim.cell.h.xx),
                double(sim.cell.h.yy));
    EXPECT_LE(worst, 1 + 1e-12);
    ASSERT_GT(first_capped_t, 0) << "cap never reached";
    EXPECT_GT(capped_steps, 1000);
    const double shrink = std::exp(-cap * (sim.time - first_capped_t));
    EXPECT_NEAR(sim.cell.h.xx / h_at_cap[0], shrink, 1e-3);
    EXPECT_NEAR(sim.cell.h.yy / h_at_cap[1], shrink, 1e-3);
  }
}

}  // namespace
