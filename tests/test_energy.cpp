// Energy and momentum conservation of a dense, frictionless, undamped periodic packing
// in a fixed cell (all components strain-controlled at zero rate: the default).
//
// Bounds (stated per scheme; omega_max = 2 sqrt(z_max kn / m_min) bounds the highest
// normal-mode frequency of the contact network: Gershgorin on the stiffness matrix,
// z_max the largest number of contacts of one particle seen in the run):
//  - Velocity Verlet is symplectic: on a linear spring network it conserves a shadow
//    energy, and each mode's energy oscillates with relative amplitude
//    (omega dt)^2 / 4 at most. Hence |E(t) - E0| / E0 <= (omega_max dt)^2 / 4 without
//    drift.
//  - Gear 4-value (c = 1/6, 5/6, 1, 1/3) is not symplectic: on x'' = -omega^2 x its
//    amplification matrix damps the energy by at most 0.1 (omega dt)^6 per step and
//    its energy oscillates by at most 0.1 (omega dt)^3 (both measured on the linear map
//    for omega dt <= 0.3). Over N steps: |E(t) - E0| / E0 <= 0.1 (omega_max dt)^3 +
//    0.1 N (omega_max dt)^6.
// Contacts open and close (the force has a kink at delta = 0), which the linear-mode
// argument ignores; the bounds hold by a wide margin in practice (see the printout).
// Time steps: Verlet dt = tc/100 (omega_max dt ~ 0.12: bound ~ 3.5e-3); Gear
// dt = tc/200 (omega_max dt ~ 0.06: bound ~ 4e-4; at tc/100 the N (omega dt)^6 term
// would make the bound 1.7e-2, too loose to catch e.g. a 2 % error in the elastic
// energy). Measured (z_max 7): Verlet ~1.2e-4, Gear ~1.3e-5.
// Linear momentum sum m h v is conserved to round-off for both schemes: pair forces
// cancel exactly pairwise and both updates are linear in the forces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

struct EnergyRun {
  double max_rel_dE = 0, bound = 0, max_rel_dp = 0, omega_dt = 0;
  int z_max = 0;
  long steps = 0;
  int contacts_min = 1 << 30, contacts_max = 0;
};

int max_coordination(const Simulation& sim) {
  auto pi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.pair_i);
  auto pj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.pair_j);
  auto touch = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.touching);
  std::vector<int> z(sim.p.n, 0);
  for (int k = 0; k < sim.nl.n_pairs; ++k)
    if (touch(k)) { ++z[pi(k)]; ++z[pj(k)]; }
  return *std::max_element(z.begin(), z.end());
}

EnergyRun run_energy(Integrator scheme, double dt_fraction, long steps) {
  // 14 x 14 = 196 disks, r_max / r_min = 5/3, packing fraction 0.85 on a jittered grid
  // (grid spacing 0.97 < mean diameter: most neighbours overlap), random velocities.
  const int nx = 14;
  std::vector<Disk> d = grid_disks(nx, nx, {1, 0, 0, 1}, 5.0 / 3.0, 0.15, 1.0, 20240607);
  const double L = std::sqrt(total_disk_area(d) / 0.85);
  for (auto& x : d) { x.x *= L; x.y *= L; }
  Simulation sim = make_sim({real(L), 0, 0, real(L)}, d);
  sim.model = dem::ModelFlags::none();
  sim.contact.zeta = 0;
  sim.contact.mu = 0;
  sim.scheme = scheme;
  sim.sort_every = 4;  // exercise re-sorting too
  sim.initialize();
  sim.dt = sim.contact_time() * dt_fraction;

  const double e0 = energies(sim.p, sim.nl, sim.cell, sim.contact).total();
  const auto p0 = momentum(sim.p, sim.cell.h);
  EnergyRun out;
  out.steps = steps;
  out.z_max = max_coordination(sim);
  for (long k = 1; k <= steps; ++k) {
    sim.step();
    if (k % 100 == 0) {
      const double e = energies(sim.p, sim.nl, sim.cell, sim.contact).total();
      out.max_rel_dE = std::max(out.max_rel_dE, std::abs(e - e0) / e0);
      out.z_max = std::max(out.z_max, max_coordination(sim));
      out.contacts_min = std::min(out.contacts_min, sim.last.contacts);
      out.contacts_max = std::max(out.contacts_max, sim.last.contacts);
    }
    if (k % 1000 == 0) {
      const auto pk = momentum(sim.p, sim.cell.h);
      const double dp = std::hypot(pk.first.x - p0.first.x, pk.first.y - p0.first.y);
      out.max_rel_dp = std::max(out.max_rel_dp, dp / p0.second);
    }
  }
  const Snapshot sn = snapshot(sim.p, sim.cell.h);
  const double m_min = *std::min_element(sn.mass.begin(), sn.mass.end());
  const double w_max = 2 * std::sqrt(out.z_max * sim.contact.kn / m_min);
  out.omega_dt = w_max * sim.dt;
  const double h = out.omega_dt;
  out.bound = scheme == Integrator::Verlet ? h * h / 4 : 0.1 * h * h * h + 0.1 * steps * std::pow(h, 6);
  std::printf("[energy] %s dt = tc*%.4f, %ld steps: max |dE|/E0 = %.3e, bound %.3e (omega_max dt = %.3f, "
              "z_max %d, contacts %d..%d), max |dP|/sum|p| = %.2e [%d threads]\n",
              scheme == Integrator::Gear ? "Gear  " : "Verlet", dt_fraction, steps, out.max_rel_dE, out.bound,
              out.omega_dt, out.z_max, out.contacts_min, out.contacts_max, out.max_rel_dp,
              int(ExecSpace().concurrency()));
  return out;
}

TEST(Energy, VerletBoundedAndMomentumConserved) {
  const EnergyRun r = run_energy(Integrator::Verlet, 1.0 / 100, 100000);
  EXPECT_GT(r.contacts_min, 100);  // dense: many contacts throughout
  EXPECT_LT(r.max_rel_dE, r.bound);
  EXPECT_LT(r.max_rel_dp, 1e-12);
}

TEST(Energy, GearBoundedAndMomentumConserved) {
  const EnergyRun r = run_energy(Integrator::Gear, 1.0 / 200, 100000);
  EXPECT_GT(r.contacts_min, 100);
  EXPECT_LT(r.max_rel_dE, r.bound);
  EXPECT_LT(r.max_rel_dp, 1e-12);
}

}  // namespace
