// Order of accuracy of the integrators on an exact harmonic oscillator.
//
// A cohesive pair without damping has f_n = kn delta - F0 while delta >= 0: with
// F0 = 50 the equilibrium overlap is delta_eq = F0 / kn = 0.05, and started at rest at
// delta_eq + A (A = 0.02 < delta_eq, so the contact never opens) the overlap is exactly
//   delta(t) = delta_eq + A cos(omega0 t),  omega0 = sqrt(kn / m_eff).
// The overlap at a fixed time T is compared with this for dt, dt/2, dt/4, dt/8.
//  - Velocity Verlet is second order: error ratio 4 per halving.
//  - Gear 4-value, c = (1/6, 5/6, 1, 1/3): on a general (nonlinear) problem the local
//    error of the positions is O(dt^4), so the global error is third order. On this
//    linear problem it is fourth order: the one-step (amplification) matrix M(omega dt)
//    of the scheme on x'' = -omega^2 x has a principal root
//      lambda = exp(i omega dt (1 + p (omega dt)^4 + ...)) (1 - q (omega dt)^6 + ...),
//    i.e. a relative frequency error O(dt^4) and an amplitude error O(dt^5) per unit
//    time (computed from M: the phase error per step falls 16-fold and |lambda| - 1
//    64-fold per halving of omega dt), and its spurious roots are damped (|lambda| <
//    1) and hardly excited, since the start is on the exact solution (at rest at the
//    turning point, x''' = 0). So the error at a fixed time T is C dt^4 (1 + O(omega dt)):
//    the observed order log2(e(dt) / e(dt/2)) is 4 + O(omega dt / (2 ln 2)), within
//    0.12 of 4 at the coarsest omega dt = 0.157 if the O(omega dt) term's constant is
//    below 1 (measured: 4.08, 4.05, 4.02, i.e. constant 0.7), and closer at each
//    halving. The test requires [3.8, 4.2] at every halving. A corrector constant
//    c0 = 19/120 (the 5-value scheme's) leaves the phase error at O(dt^4) but makes
//    |lambda| - 1 larger than O(dt^5) per step: observed orders 3.76, 3.56, 3.37, falling
//    towards 3, outside the window (checked on a scratch copy of the kernels, as was
//    c1 = 4/5).
// Also: a stress-controlled cell under an external load with no particle stress has a
// constant acceleration, which both schemes integrate exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "same_state.hpp"

using namespace dem;
using namespace dem::test;

namespace {

constexpr double kF0 = 50, kAmp = 0.02;

// Overlap error at time T for n_steps steps of size T / n_steps.
double oscillator_error(Integrator scheme, double T, long n_steps, double* omega0 = nullptr) {
  const double r = 0.5, kn = 1000;
  const double delta0 = kF0 / kn + kAmp;
  std::vector<Disk> d(2);
  d[0] = {6.0, 7.0, r};
  d[1] = {6.0 + 2 * r - delta0, 7.0, r};
  Simulation sim = make_sim({20, 0, 0, 20}, d, kn);
  sim.contact.f0 = real(kF0);
  sim.contact.zeta = 0;
  sim.model = dem::ModelFlags::none().with_cohesion();
  sim.scheme = scheme;
  sim.initialize();
  EXPECT_EQ(sim.make_contacts_cohesive(), 1);
  sim.initialize();  // accelerations with the bond
  sim.dt = real(T / n_steps);
  sim.run(n_steps);
  EXPECT_EQ(sim.bonds_broken, 0);
  const Snapshot sn = snapshot(sim.p, sim.cell.h);
  const double delta = 2 * r - norm(branch(sim.cell.h, sn.s[0], sn.s[1]));
  const double m = disk_mass(r), meff = m / 2, w0 = std::sqrt(kn / meff);
  if (omega0) *omega0 = w0;
  return std::abs(delta - (kF0 / kn + kAmp * std::cos(w0 * T)));
}

std::vector<double> errors(Integrator scheme, double* omega_dt0) {
  double w0 = 0;
  oscillator_error(scheme, 1, 1, &w0);
  const double period = 2 * kPi / w0;
  const double T = 2.37 * period;
  const long n0 = 95;  // omega0 dt = 2 pi 2.37 / 95 = 0.157 (tc / 20)
  if (omega_dt0) *omega_dt0 = w0 * T / n0;
  std::vector<double> e;
  for (long k = 0; k < 4; ++k) e.push_back(oscillator_error(scheme, T, n0 << k));
  return e;
}

void report(const char* name, const std::vector<double>& e, double omega_dt0) {
  std::printf("[order] %s omega0 dt = %.4f: errors", name, omega_dt0);
  for (double x : e) std::printf(" %.3e", x);
  std::printf("; observed orders");
  for (size_t k = 0; k + 1 < e.size(); ++k) std::printf(" %.3f", std::log2(e[k] / e[k + 1]));
  std::printf("\n");
}

TEST(IntegratorOrder, VerletIsSecondOrder) {
  double wdt = 0;
  const auto e = errors(Integrator::Verlet, &wdt);
  report("Verlet", e, wdt);
  for (size_t k = 0; k + 1 < e.size(); ++k) {
    const double order = std::log2(e[k] / e[k + 1]);
    EXPECT_GT(order, 1.9);
    EXPECT_LT(order, 2.1);
  }
  EXPECT_LT(e.back(), 1e-3 * kAmp);
}

TEST(IntegratorOrder, GearIsFourthOrderOnLinearOscillator) {
  double wdt = 0;
  const auto e = errors(Integrator::Gear, &wdt);
  report("Gear", e, wdt);
  for (size_t k = 0; k + 1 < e.size(); ++k) {
    const double order = std::log2(e[k] / e[k + 1]);
    EXPECT_GE(order, 3.8) << "halving " << k;
    EXPECT_LE(order, 4.2) << "halving " << k;
  }
  EXPECT_LT(e.back(), 1e-6 * kAmp);
}

// Stress-controlled yy with sigma_ext.yy = s and no particle stress (particles apart
// and at rest): m_h hddot_yy = A (0 - s) / h_yy = -h_xx s (diagonal cell), a constant,
// so h_yy(t) = h0 - h_xx s t^2 / (2 m_h), integrated exactly by both schemes; the
// strain-controlled xx component moves at its imposed rate.
TEST(IntegratorOrder, StressControlledCellConstantLoad) {
  for (Integrator scheme : {Integrator::Gear, Integrator::Verlet}) {
    std::vector<Disk> d(2);
    d[0] = {3, 3, 0.5};
    d[1] = {12, 14, 0.5};
    Simulation sim = make_sim({20, 0, 0, 22}, d);
    sim.model = dem::ModelFlags::none().with_friction().with_rotation().with_damping();
    sim.scheme = scheme;
    sim.cell.mode[3] = Control::Stress;
    sim.cell.sigma_ext.yy = 1.5;
    sim.cell.mass = 40;
    sim.cell.rate.xx = -0.02;
    sim.initialize();
    sim.dt = 1e-3;
    const long n = 1000;
    sim.run(n);
    const double t = n * 1e-3;
    const double hxx = 20 - 0.02 * t;
    EXPECT_NEAR(sim.cell.h.xx, hxx, 1e-12);
    // hxx changes linearly, so the acceleration -h_xx(t) s / m_h is linear in t:
    // h_yy = 22 - s/m_h (20 t^2/2 - 0.02 t^3/6). Gear integrates cubics exactly;
    // Verlet's error for the linear part of the acceleration is O(dt^2 t).
    const double s = 1.5, mh = 40;
    const double hyy = 22 - s / mh * (20 * t * t / 2 - 0.02 * t * t * t / 6);
    EXPECT_NEAR(sim.cell.h.yy, hyy, scheme == Integrator::Gear ? 1e-10 : 1e-9)
        << (scheme == Integrator::Gear ? "Gear" : "Verlet");
    EXPECT_LT(sim.cell.h.yy, 22);  // compression positive: an external pressure shrinks the cell
    EXPECT_EQ(sim.cell.h.xy, 0);
    EXPECT_EQ(sim.cell.h.yx, 0);
  }
}

// Simulation::run(n) does the next step's particle predictor in the same pass as each
// step's corrector; n single steps run the passes apart. The arithmetic per particle is
// the same, so the states must agree bit for bit, across neighbour rebuilds and
// re-sorts, with a moving cell, for both schemes.
TEST(FusedPasses, RunOfStepsEqualsSingleSteps) {
  for (Integrator scheme : {Integrator::Gear, Integrator::Verlet}) {
    SCOPED_TRACE(scheme == Integrator::Gear ? "Gear" : "Verlet");
    Simulation a = bonded_packing(scheme), b = bonded_packing(scheme);
    const int builds0 = a.nl.builds;
    a.run(400);
    for (int k = 0; k < 400; ++k) b.step();
    EXPECT_GT(a.nl.builds, builds0 + 1);
    expect_same_state(a, b);
  }
}

}  // namespace
