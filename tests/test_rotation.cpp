// Rotational dynamics of disks (SPEC: J = m r^2 / 2). Two equal disks held at the
// cohesive equilibrium overlap (f_el = F0, so no normal force), with friction that never
// slides, start at rest but for a spin omega0 of one of them. Only the tangential spring
// acts: the slip u = (v_j - v_i).t - (omega_i r_i + omega_j r_j) obeys
//   u'' = -kt (1/m_i + 1/m_j + r_i^2/J_i + r_j^2/J_j) u = -6 kt / m u   (J = m r^2 / 2),
// so f_t oscillates at omega_t = sqrt(6 kt / m) (a ring, J = m r^2, would give sqrt(4 kt / m)),
// and the angular momentum about the centre of mass, L = sum J omega + m (x - x_c) x v,
// changes only because the contact force's lever arm is the radius r (the DEM convention,
// SPEC), not the distance d/2 to the contact point: the torques -r f_t on each disk and
// the moment d f_t of the pair of tangential forces leave dL/dt = -delta f_t. So
// L(t) - L(0) + int delta f_t dt = 0 up to the scheme's error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

struct Result { double half_period, omega_t, l0, l_dev, l_change; };

Result spin_pair(Integrator scheme) {
  const double r = 0.5, kn = 1000, f0 = 5, omega0 = 0.2;
  const Mat2 h{20, 0, 0, 20};
  std::vector<Disk> d(2);
  d[0] = {6.0, 7.0, r, 0, 0, omega0};
  d[1] = {6.0 + 2 * r - f0 / kn, 7.0, r};
  Simulation sim = make_sim(h, d, kn);
  sim.contact.f0 = real(f0);
  sim.contact.mu = real(100);
  sim.contact.zeta = 0;
  sim.model = dem::ModelFlags::none().with_friction().with_cohesion().with_rotation();
  sim.scheme = scheme;
  sim.initialize();
  EXPECT_EQ(sim.make_contacts_cohesive(), 1);
  sim.initialize();
  const double m = disk_mass(r), J = m * r * r / 2;
  Result res;
  res.omega_t = std::sqrt(6 * double(sim.contact.kt) / m);
  sim.dt = real(2 * kPi / res.omega_t / 200);
  double delta = 0;
  auto angular_momentum = [&] {
    const Snapshot sn = snapshot(sim.p, h);
    delta = 2 * r - norm(branch(h, sn.s[0], sn.s[1]));
    const Vec2 xc = real(0.5) * (sn.x[0] + sn.x[1]);
    double l = 0;
    for (int g = 0; g < 2; ++g) {
      const Vec2 x = sn.x[g] - xc, v = h * sn.v[g];
      l += J * sn.omega[g] + m * (x.x * v.y - x.y * v.x);
    }
    return l;
  };
  res.l0 = angular_momentum();
  res.l_dev = res.l_change = 0;
  std::vector<double> crossings;
  double prev = 0, torque_integral = 0, prev_torque = 0;  // int delta f_t dt (trapezoid)
  for (int k = 1; k <= 800; ++k) {  // four periods
    sim.step();
    const double ft = double(host(sim.nl.ft)[0]);
    if (k > 1 && (ft > 0) != (prev > 0)) crossings.push_back((k - 1 + prev / (prev - ft)) * double(sim.dt));
    prev = ft;
    const double l = angular_momentum(), torque = delta * ft;
    torque_integral += 0.5 * (prev_torque + torque) * double(sim.dt);
    prev_torque = torque;
    res.l_dev = std::max(res.l_dev, std::abs(l - res.l0 + torque_integral));
    res.l_change = std::max(res.l_change, std::abs(l - res.l0));
  }
  EXPECT_EQ(sim.bonds_broken, 0);
  EXPECT_GE(crossings.size(), 6u);
  res.half_period = crossings.size() > 1 ? (crossings.back() - crossings.front()) / double(crossings.size() - 1) : 0;
  return res;
}

TEST(Rotation, TangentialModeAndAngularMomentumOfSpinningDisk) {
  for (Integrator scheme : {Integrator::Gear, Integrator::Verlet}) {
    SCOPED_TRACE(scheme == Integrator::Gear ? "Gear" : "Verlet");
    const Result r = spin_pair(scheme);
    // omega_t dt = 2 pi / 200: either scheme's frequency error is below 1e-3.
    EXPECT_NEAR(r.half_period * r.omega_t / kPi, 1, 2e-3);
    // The balance holds to the schemes' error (the ring's J would leave (J' - J) omega,
    // of order the whole momentum); and the lever-arm term is seen (not below the error).
    std::printf("[rotation] omega_t T/2 / pi %.6f, |L - L0 + int delta f_t| %.2e, |L - L0| %.2e of L0\n",
                r.half_period * r.omega_t / kPi, r.l_dev / std::abs(r.l0), r.l_change / std::abs(r.l0));
    EXPECT_LT(r.l_dev, 1e-5 * std::abs(r.l0));
    EXPECT_GT(r.l_change, 10 * r.l_dev);
  }
}

}  // namespace
