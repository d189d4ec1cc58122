// Numerical stability at the extremes of the parameter space. Every test checks a
// number against physics (an analytic result, a conservation law, a brute-force
// reference or a bound derived from the integrator's theory); the criterion is stated
// next to each test. The systems are small (2 to 64 disks), so the suite runs on one
// thread (see tests/CMakeLists.txt); the measured numbers are printed ("[stability]")
// and recorded in docs/stability.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "measures.hpp"
#include "stability.hpp"
#include "stages.hpp"

using namespace dem;
using namespace dem::test;

namespace {

// ---------------------------------------------------------------------------------
// Shared: a small dense packing under isotropic stress sigma0 = 1.
// ---------------------------------------------------------------------------------

// The protocol's settling stage (scenes/quick.toml's compress and settle): both diagonal
// components stress-controlled at sigma0, m_h = mass_ratio x total mass, eta =
// damping_ratio x 2 sqrt(m_h kn), until the app's equilibrium criteria (max_k |Sigma_kk /
// sigma0 - 1| < 1e-3, kinetic energy of the load-bearing disks / elastic energy < 1e-5,
// mean resultant / mean contact force < 1e-3, checked every 200 steps) or max_steps.
protocol::Stage settle_stage(double mass_ratio, double damping_ratio, long max_steps) {
  protocol::Stage st;
  st.name = "settle";
  st.xx = st.yy = {protocol::Axis::Mode::Stress, 1};
  st.cell_mass = mass_ratio;
  st.cell_damping = damping_ratio;
  st.until.equilibrium = true;
  st.until.steps = max_steps;
  return st;
}

protocol::RunState run_state(const Simulation& sim) {
  protocol::RunState run;
  run.total_mass = protocol::total_mass(sim.p);
  run.frame.h_ref = sim.cell.h;
  return run;
}

// The protocol's cell control of the settling stage; the test sets the contact model.
void stress_control(Simulation& sim, double sigma0, double mass_ratio, double damping_ratio) {
  protocol::RunState run = run_state(sim);
  protocol::Protocol(sim, run, protocol::Units{sigma0, 1, 1}, 0).set_cell_control(settle_stage(mass_ratio, damping_ratio, 1));
}

struct SettleResult {
  long steps = 0;
  bool converged = false;
  double stress_err = 0, ke_ratio = 0, unbalanced = 0;
  double max_rel_overlap = 0;
  double max_ke = 0;          // largest kinetic energy seen at a check
  bool finite = true;
};

bool finite_state(const Simulation& sim) {
  const Mat2 st = sim.last.stress();
  return std::isfinite(double(st.xx + st.xy + st.yx + st.yy)) && std::isfinite(double(sim.cell.h.det()));
}

// Watches a settling stage: the kinetic energy at every check, and a blow-up (the
// protocol's: a non-finite stress or cell, an overlap beyond a radius) as not finite.
struct SettleWatch : protocol::Sink {
  struct Blowup {};
  SettleWatch(const Simulation& s, const protocol::RunState& r, SettleResult& o) : sim(s), run(r), out(o) {}
  void step_done() override {
    if (run.loop.step % 200 == 0) check();
  }
  void blowup(const std::string&) override { throw Blowup{}; }
  void check() {
    const Energies e = energies(sim.p, sim.nl, sim.cell, sim.contact);
    out.max_ke = std::max(out.max_ke, double(e.kinetic_translation + e.kinetic_rotation));
  }
  const Simulation& sim;
  const protocol::RunState& run;
  SettleResult& out;
};

// The protocol's settling loop on the cell control and contact model already set.
SettleResult settle(Simulation& sim, double sigma0, long max_steps) {
  SettleResult r;
  protocol::RunState run = run_state(sim);
  protocol::Protocol proto(sim, run, protocol::Units{sigma0, 1, 1}, 0);
  const protocol::Stage st = settle_stage(1, 0, max_steps);  // advance_stage reads its until only
  SettleWatch watch(sim, run, r);
  proto.start_stage(st);
  try {
    proto.advance_stage(st, watch);
  } catch (const SettleWatch::Blowup&) {
    r.finite = false;
    return r;
  }
  watch.check();
  r.steps = run.loop.step;
  const Mat2 s = sim.last.stress();
  r.stress_err = std::max(std::abs(s.xx / sigma0 - 1), std::abs(s.yy / sigma0 - 1));
  // The app's criterion: the kinetic energy of the load-bearing disks (rattlers left out).
  std::vector<char> rattler;
  coordination(sim.p, sim.nl, sim.model.friction && sim.contact.mu > 0 ? 2 : 3, nullptr, &rattler);
  const Energies e = energies(sim.p, sim.nl, sim.cell, sim.contact, nullptr, &rattler);
  const double ke = e.kinetic_translation + e.kinetic_rotation;
  r.ke_ratio = e.elastic > 0 ? ke / e.elastic : 1;
  r.unbalanced = unbalanced_force(sim.p, sim.nl, sim.cell, sim.contact);
  r.converged = r.stress_err < 1e-3 && r.ke_ratio < 1e-5 && r.unbalanced < 1e-3;
  r.max_rel_overlap = max_relative_overlap(sim.p, sim.nl, sim.cell);
  return r;
}

// Sets every velocity (and the Gear derivatives above the acceleration) to zero: a new
// stage starts from the previous equilibrium at rest. Without it, a rattler (a disk
// without contacts, which no damper reaches) keeps the kinetic energy it had, while the
// elastic energy drops as 1 / kappa, and kinetic / elastic grows tenfold per stage.
void quench(Simulation& sim) {
  Kokkos::deep_copy(sim.p.v, real(0)); Kokkos::deep_copy(sim.p.b, real(0));
  Kokkos::deep_copy(sim.p.omega, real(0)); Kokkos::deep_copy(sim.p.alpha3, real(0));
  sim.cell.hd = Mat2{}; sim.cell.hddd = Mat2{};
}

// Sets the stiffness kn = kt = kappa (sigma0 = <d> = 1) and the time step
// dt = dt_fraction * contact time; the cell damping follows the new kn.
void set_stiffness(Simulation& sim, double kappa, double dt_fraction, double cell_damping_ratio = 0.1) {
  sim.contact.kn = real(kappa);
  sim.contact.kt = real(kappa);
  sim.cell.damping = real(cell_damping_ratio * 2 * std::sqrt(double(sim.cell.mass) * kappa));
  sim.dt = real(dt_fraction) * sim.contact_time();
}

// 8 x 8 = 64 disks, r_max / r_min = 5/3, on a jittered grid at packing fraction 0.80,
// frictionless with damping zeta = 0.1 (the app's default), Gear at dt = tc / 10,
// compressed isotropically to sigma0 = 1 at kappa = 100 (cheap: few steps per time
// unit), then re-settled at each stiffness of `kappas` in turn, each from the previous
// equilibrium at rest (the overlaps shrink by the stiffness ratio while the contact
// network hardly changes, so a stage takes 1e4 to 5e4 steps instead of the
// sqrt(kappa)-growing count of a compression from scratch). on_level is called at each
// equilibrium. (With zeta = 0.5 at this dt, Gear is beyond its damped stability limit
// for the packing's highest modes and the packing never settles: see test 2.)
template <class F>
Simulation packing_chain(const std::vector<double>& kappas, F&& on_level, double zeta = 0.1, double dtf = 0.1,
                         int nx = 8) {
  std::vector<Disk> d = grid_disks(nx, nx, {1, 0, 0, 1}, 5.0 / 3.0, 0.1, 0.0, 31337);
  const double L = std::sqrt(total_disk_area(d) / 0.80);
  for (auto& x : d) { x.x *= L; x.y *= L; }
  Simulation sim = make_sim({real(L), 0, 0, real(L)}, d, 100, 0.1);
  sim.model = dem::ModelFlags::none().with_damping();
  sim.contact.mu = 0; sim.contact.f0 = 0; sim.contact.zeta = real(zeta);
  sim.scheme = Integrator::Gear;
  sim.sort_every = 10;
  stress_control(sim, 1.0, 1.0, 0.1);
  sim.cell.max_strain_rate = 0.01;  // as the app: the loose grid collapses slowly
  set_stiffness(sim, 100, dtf);
  sim.initialize();
  SettleResult r = settle(sim, 1.0, 200000);
  sim.cell.max_strain_rate = 0;
  on_level(100.0, sim, r);
  for (double kappa : kappas) {
    if (kappa <= 100) continue;
    set_stiffness(sim, kappa, dtf);
    // Up to three attempts: a rattler (no contacts, so no damper) that the re-settling set
    // moving loses its energy only in rare collisions, so kinetic / elastic energy
    // (elastic ~ 1 / kappa) decays over many more steps than the contact network needs,
    // and how many depends on round-off (any change of arithmetic or summation order). Stopping the particles once more
    // leaves the network's equilibrium, which is what is measured.
    for (int attempt = 0; attempt < 3; ++attempt) {
      quench(sim);
      sim.initialize();
      r = settle(sim, 1.0, 100000);
      if (r.converged) break;
    }
    on_level(kappa, sim, r);
  }
  return sim;
}

// ---------------------------------------------------------------------------------
// 1. Stiffness number kappa = kn / (sigma0 <d>) from 1e2 to 1e6.
// ---------------------------------------------------------------------------------
// A frictionless packing at equilibrium under sigma0 carries a mean contact force
// <f> = 2 p A / sum_c l_c (the isotropic part of the Love-Weber stress, p = sigma0), i.e.
// of order sigma0 <d>, so its overlaps are delta = f / kn ~ sigma0 <d> / kn: they scale
// as 1 / kappa at a fixed contact network. Criteria at each kappa:
//  - equilibrium reached (the app's criteria, EXPECT_TRUE(converged)), and the stress it
//    stopped on is the packing's: the elastic Love-Weber stress computed on the host from
//    the overlaps, (1/A) sum kn delta n (x) l, has |Sigma_kk / sigma0 - 1| < 2e-3 (the
//    criterion's 1e-3 plus what the host sum leaves out: the dashpot and kinetic parts.
//    At kinetic / elastic energy < 1e-5 the velocities are v ~ sqrt(1e-5 kn <delta^2> / m),
//    dashpot forces 2 zeta sqrt(kn m_eff) v <= 2 zeta sqrt(1.5e-5) kn delta = 8e-4 kn delta
//    at zeta = 0.1 and <delta^2> / <delta>^2 <= 1.5, the kinetic stress m v^2 / A a
//    further 1e-5 delta / <d> of it). A stress reduction off by a factor (or missing the
//    1/A) leaves the cell at the wrong overlaps and fails this;
//  - R = max relative overlap / (sigma0 <d> / kn) is O(1): 1 <= R <= 30 (the largest
//    force of ~130 contacts is a few times the mean, and it is measured relative to the
//    smaller radius, >= r_min = 0.375 <d>); over the four decades this is the 1 / kappa
//    scaling (delta ~ kappa^-1/2, say, would give R = 500 at 1e6). While the network
//    changes (52, 5 and 8 contacts of ~125 between the levels up to 1e5) no bound on R's
//    change per decade follows from the physics, so none is asserted there. Where the
//    network is the same as at the previous level (from 1e5 to 1e6 here; the test prints
//    the count), f_max / sigma0 is a function of the geometry alone, and R changes by at
//    most the sum of: the two levels' stress tolerances (2 x 1e-3), their residual forces
//    (mean resultant < 1e-3 <f>, <= 1e-3 f_max each), and the geometry's change, delta_max /
//    r_min = R / kappa_prev = 1e-4 of a radius times the network's sensitivity: |R_step - 1|
//    <= 1e-2;
//  - the mean overlap equals <f> / kn with <f> from the stress identity above within 2 %;
//  - energy: the kernel's elastic energy (dem::energies) equals the host's sum kn delta^2 / 2
//    over the contacts within 1e-12 (frictionless: no spring term), and is at most 3
//    N_c <f>^2 / (2 kn) (force distributions have <f^2> / <f>^2 < 3); the kinetic energy
//    never exceeds the elastic energy E_s stored at the start of the
//    stage (same overlaps, kn ten times larger): by the energy balance of the damped
//    system with the cell, KE + E_el + cell KE + sigma0 A <= E_s + sigma0 A0, and the
//    over-stressed cell first expands (A > A0), so KE <= E_s (measured: 0.05 E_s).
struct OverlapStats {
  double max_rel = 0, mean = 0, mean_force_from_stress = 0, elastic = 0, f2_over_f_sq = 0;
  double elastic_host = 0;  // sum kn delta^2 / 2 over the contacts, on the host
  Mat2 stress_host;         // (1/A) sum kn delta n (x) l over the contacts (elastic Love-Weber)
  std::set<GidPair> network;
  int contacts = 0;
};

OverlapStats overlap_stats(const Simulation& sim) {
  const Snapshot sn = snapshot(sim.p, sim.cell.h);
  auto pi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.pair_i);
  auto pj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.pair_j);
  auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.gid);
  OverlapStats o;
  double sum_delta = 0, sum_l = 0, sum_f2 = 0;
  for (int k = 0; k < sim.nl.n_pairs; ++k) {
    const int a = gid(pi(k)), b = gid(pj(k));
    const Vec2 l = branch(sim.cell.h, sn.s[a], sn.s[b]);
    const double dist = norm(l), delta = sn.radius[a] + sn.radius[b] - dist;
    if (delta < 0) continue;
    ++o.contacts;
    o.network.insert({std::min(a, b), std::max(a, b)});
    sum_delta += delta;
    sum_l += dist;
    sum_f2 += double(sim.contact.kn) * delta * double(sim.contact.kn) * delta;
    const double f = double(sim.contact.kn) * delta;  // along n = l / dist (repulsive: compression positive)
    o.stress_host.xx += real(f * l.x * l.x / dist); o.stress_host.xy += real(f * l.x * l.y / dist);
    o.stress_host.yx += real(f * l.y * l.x / dist); o.stress_host.yy += real(f * l.y * l.y / dist);
    o.max_rel = std::max(o.max_rel, delta / std::min(sn.radius[a], sn.radius[b]));
  }
  const Mat2 st = sim.last.stress_contact;
  const double p = 0.5 * (st.xx + st.yy);
  o.mean = sum_delta / o.contacts;
  o.mean_force_from_stress = 2 * p * sim.cell.area() / sum_l;
  o.elastic = energies(sim.p, sim.nl, sim.cell, sim.contact).elastic;
  const double fmean = double(sim.contact.kn) * o.mean;
  o.f2_over_f_sq = (sum_f2 / o.contacts) / (fmean * fmean);
  o.elastic_host = sum_f2 / (2 * double(sim.contact.kn));
  o.stress_host = real(1 / double(sim.cell.area())) * o.stress_host;
  return o;
}

class StiffnessNumber : public ::testing::TestWithParam<double> {};

TEST_P(StiffnessNumber, OverlapScalesAsOneOverKappaAtImposedStress) {
  const double target = GetParam();
  std::vector<double> kappas;
  for (double k = 100; k <= target * 1.001; k *= 10) kappas.push_back(k);
  double R100 = 0, R_prev = 0;
  double e_start = 0;
  std::set<GidPair> network_prev;
  packing_chain(kappas, [&](double kappa, Simulation& sim, const SettleResult& r) {
    SCOPED_TRACE("kappa = " + std::to_string(kappa));
    const OverlapStats o = overlap_stats(sim);
    int changed = 0;
    for (const auto& c : o.network) changed += !network_prev.count(c);
    for (const auto& c : network_prev) changed += !o.network.count(c);
    network_prev = o.network;
    std::printf("[stability] kappa %.0e: %d contacts, %d changed since the previous level; host stress %.6f %.6f %.2e, "
                "elastic energy kernel/host - 1 %.1e\n", kappa, o.contacts, changed, double(o.stress_host.xx),
                double(o.stress_host.yy), double(o.stress_host.xy), o.elastic / o.elastic_host - 1);
    const double scale = 1.0 / kappa;  // sigma0 <d> / kn
    const double R = o.max_rel / scale;
    if (kappa == 100) R100 = R;
    const double R_step = R_prev > 0 ? R / R_prev : 1;
    R_prev = R;
    std::printf("[stability] kappa %.0e: %s after %ld steps, |S/s0-1| %.1e, ke/el %.1e, unb %.1e; "
                "max rel overlap %.3e = %.2f sigma0<d>/kn (R/R(100) %.3f, per decade %.3f), mean overlap kn/<f> %.4f, "
                "<f^2>/<f>^2 %.3f, max ke / stored %.2f\n",
                kappa, r.converged ? "settled" : "NOT settled", r.steps, r.stress_err, r.ke_ratio, r.unbalanced,
                o.max_rel, R, R / R100, R_step, o.mean * kappa / o.mean_force_from_stress, o.f2_over_f_sq,
                e_start > 0 ? r.max_ke / e_start : 0.0);
    EXPECT_TRUE(r.finite);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(std::abs(o.stress_host.xx - 1), 2e-3);
    EXPECT_LT(std::abs(o.stress_host.yy - 1), 2e-3);
    EXPECT_GE(R, 1.0);
    EXPECT_LE(R, 30.0);
    if (kappa > 100 && changed == 0) EXPECT_NEAR(R_step, 1.0, 1e-2);
    EXPECT_NEAR(o.mean * kappa / o.mean_force_from_stress, 1.0, 0.02);
    EXPECT_NEAR(o.elastic, o.elastic_host, 1e-12 * o.elastic_host);
    EXPECT_LE(o.f2_over_f_sq, 3.0);
    if (e_start > 0) EXPECT_LE(r.max_ke, e_start);
    // Stored elastic energy at the start of the next stage (same overlaps, kn x 10).
    e_start = 10 * o.elastic;
  });
}

INSTANTIATE_TEST_SUITE_P(Kappa, StiffnessNumber, ::testing::Values(1e2, 1e3, 1e4, 1e5, 1e6),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "kappa_1e" + std::to_string(int(std::lround(std::log10(info.param))));
                         });

// ---------------------------------------------------------------------------------
// 2. Time step near the stability limit of each integrator.
// ---------------------------------------------------------------------------------
// A bonded (cohesive), frictionless, undamped pair of equal disks oscillating about its
// equilibrium overlap delta_eq = F0 / kn with amplitude A0 = 0.2 delta_eq never opens,
// so the contact is an exact linear spring: x'' = -omega^2 x, omega = sqrt(kn / m_eff),
// and the contact time of Simulation::contact_time() is tc = pi / omega. The linear
// stability limits are therefore exact:
//  - velocity Verlet: omega dt < 2, dt / tc < 2 / pi = 0.6366;
//  - Gear 4-value (1/6, 5/6, 1, 1/3): the spectral radius of its amplification matrix
//    on x'' = -omega^2 x exceeds 1 for omega dt > sqrt(2) (computed below from the
//    matrix, as the reference), dt / tc < sqrt(2) / pi = 0.4502.
// Criteria: at 0.9 x the limit the amplitude stays bounded over 4000 steps (Verlet: by
// its invariant, |x| <= A0 / sqrt(1 - (omega dt)^2 / 4); Gear is dissipative there: no
// growth) and the bond holds; at 1.1 x the limit the amplitude grows by more than 10x
// (the bond breaks) within 200 steps; the limit measured by bisection on the kernels
// equals the analytic one (the one-step matrix's) within 2e-3 relative.
//
// Why that resolution is reachable. Near the limit h* the one-step matrix has one
// critical root: Gear, damped or not, a real root near -1 (a period-2 mode) whose
// modulus is 1 + k (h / h* - 1) with k = 3.0 (zeta 0), 1.4 (0.1), 0.9 (0.5), the other
// roots at |lambda| <= 0.86; Verlet, its pair of roots (undamped: both on the unit circle
// below h* = 2, 1 + sqrt(8 eps) above; damped: a real root near -1 with k = 20 or more).
// The measurement runs N = 4000 steps and compares the largest amplitude in
// W2 = steps [N/4, N/2) with that in W4 = [3N/4, N): after N/4 = 1000 steps the other
// Gear roots have decayed by 0.86^1000 = 1e-65, so both windows see the critical mode
// alone and W4 / W2 = |lambda|^(N/2). The step is called unstable if the bond breaks or
// W4 > 2 W2 (and W4 > 1e-6 A0, above the round-off of |h| eps = 4e-15 in delta, 2e-11 A0:
// a strongly damped run that has decayed to round-off is stable). Below the limit
// |lambda| <= 1 gives W4 <= W2 (Verlet's neutral oscillation: W4 = W2 up to the sampling
// of its maxima, far below a factor 2), so no stable step is called unstable; above it,
// the factor 2 is reached for k eps N / 2 > ln 2, eps > 3.9e-4 at the smallest k = 0.9
// (the test checks this with the matrix: |lambda(h* (1 + 1e-3))|^(N/2) >= 2). The
// misclassified band is thus (h*, h* (1 + 4e-4)), and the bisection (16 halvings of
// [0.02, 1] or [0.3, 0.9] in dt / tc: 1.5e-5, 1e-4 of the smallest limit) ends within
// 5e-4 of h*, inside 2e-3. The ratio W4 / W2 does not depend on how strongly the start
// excites the critical mode, only that it is above the 1e-6 floor; the smooth start
// (x''' = 0) excites Gear's period-2 mode weakly, which is why the earlier criterion,
// growth to 5 A0, measured the zeta = 0.5 limit 0.6 % high. The measurement runs also set
// Gear's third derivative to omega^3 A0 at the start, so that the mode is there at O(1)
// whatever the start (the measured limits are the same with and without it).

// The Gear limit of its amplification matrix on x'' = -h^2 x (dt = 1), by power
// iteration and bisection (kernels/stability.cpp).
double gear_limit_omega_dt() { return stable_omega_dt(Integrator::Gear, 0); }

// With viscous damping the growth factor of each scheme's one-step map and its limit come
// from dem::linear_growth / dem::stable_omega_dt (kernels/stability.cpp: the same maps
// on x'' = -h^2 x - 2 zeta h x', the force evaluated where each scheme evaluates it).
double damped_limit(Integrator scheme, double zeta) { return stable_omega_dt(scheme, zeta); }

struct PairRun {
  double max_amp_first = 0, max_amp_last = 0;  // max |delta - delta_eq| / A0 over the first / last quarter
  double max_amp_second = 0;                   // ... over the second quarter (W2 above; the last is W4)
  bool broken = false;
  long steps = 0;
};

// kick: Gear's relative third derivative at the start, in units of omega^3 A0.
PairRun bonded_pair(Integrator scheme, double dt_fraction, long steps, double stop_amp = 1e300, double zeta = 0,
                    double kick = 0) {
  const double r = 0.5, kn = 1000, f0 = 1, delta_eq = f0 / kn, a0 = 0.2 * delta_eq;
  std::vector<Disk> d(2);
  d[0] = {10, 10, r};
  d[1] = {10 + 2 * r - (delta_eq + a0), 10, r};
  Simulation sim = make_sim({20, 0, 0, 20}, d, kn, 0.1);
  sim.model = dem::ModelFlags::none().with_cohesion().with_damping(zeta > 0);
  sim.contact.f0 = real(f0); sim.contact.zeta = real(zeta); sim.contact.mu = 0;
  sim.scheme = scheme;
  sim.initialize();
  if (sim.make_contacts_cohesive() != 1) ADD_FAILURE() << "pair not bonded";
  sim.initialize();
  sim.dt = real(dt_fraction) * sim.contact_time();
  if (kick != 0) {
    const double w = std::sqrt(kn / (disk_mass(r) / 2));
    auto b = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.b);
    auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.gid);
    for (int i = 0; i < 2; ++i) b(i, 0) += (gid(i) == 1 ? 0.5 : -0.5) * kick * w * w * w * a0 / 20;  // reduced
    Kokkos::deep_copy(sim.p.b, b);
  }
  PairRun out;
  for (long k = 0; k < steps; ++k) {
    sim.step();
    out.steps = k + 1;
    if (sim.bonds_broken > 0 || sim.last.cohesive == 0) { out.broken = true; break; }
    const double amp = std::abs(sim.last.fn_sum / kn - delta_eq) / a0;
    if (!std::isfinite(amp)) { out.broken = true; break; }
    if (k < steps / 4) out.max_amp_first = std::max(out.max_amp_first, amp);
    if (k >= steps / 4 && k < steps / 2) out.max_amp_second = std::max(out.max_amp_second, amp);
    if (k >= steps - steps / 4) out.max_amp_last = std::max(out.max_amp_last, amp);
    if (amp > stop_amp) break;
  }
  if (out.broken) out.max_amp_last = std::numeric_limits<double>::infinity();
  return out;
}

// Bisection on the kernels (criterion above): unstable when the bond breaks, or the
// amplitude grows by more than 2x from W2 to W4 (and is above round-off), in 4000 steps.
double measured_limit(Integrator scheme, double lo, double hi, double zeta = 0) {
  for (int it = 0; it < 16; ++it) {
    const double m = 0.5 * (lo + hi);
    const PairRun r = bonded_pair(scheme, m, 4000, 1e3, zeta, 1.0);
    const bool unstable = r.broken || r.steps < 4000 || (r.max_amp_last > 2 * r.max_amp_second && r.max_amp_last > 1e-6);
    (unstable ? hi : lo) = m;
  }
  return 0.5 * (lo + hi);
}

// The premise of the resolution argument: 2000 steps at 1e-3 above the limit grow the
// critical mode by at least 2 (from the one-step matrix).
double growth_over_half_run(Integrator scheme, double zeta, double h_limit) {
  return std::pow(linear_growth(scheme, h_limit * (1 + 1e-3), zeta), 2000);
}

TEST(TimeStepLimit, VerletBinaryContact) {
  const double limit = 2 / kPi;
  const PairRun below = bonded_pair(Integrator::Verlet, 0.9 * limit, 4000);
  const double h = 0.9 * 2, amp_bound = 1 / std::sqrt(1 - h * h / 4);
  const PairRun above = bonded_pair(Integrator::Verlet, 1.1 * limit, 200, 10.0);
  const double measured = measured_limit(Integrator::Verlet, 0.3, 0.9);
  std::printf("[stability] Verlet pair: dt/tc = 0.9 x limit: amplitude %.3f (first quarter) %.3f (last), bound %.3f; "
              "1.1 x limit: %s after %ld steps; limit measured %.5f, analytic 2/pi = %.5f\n",
              below.max_amp_first, below.max_amp_last, amp_bound, above.broken ? "bond broken" : "grew",
              above.steps, measured, limit);
  EXPECT_FALSE(below.broken);
  EXPECT_LE(below.max_amp_last, amp_bound * 1.001);
  EXPECT_LE(below.max_amp_first, amp_bound * 1.001);
  EXPECT_TRUE(above.broken || above.max_amp_last > 10);
  EXPECT_GE(growth_over_half_run(Integrator::Verlet, 0, 2), 2);
  EXPECT_NEAR(measured / limit, 1, 2e-3);
}

TEST(TimeStepLimit, GearBinaryContact) {
  const double h_limit = gear_limit_omega_dt(), limit = h_limit / kPi;
  EXPECT_NEAR(h_limit, std::sqrt(2.0), 1e-3);  // the amplification matrix's limit
  const PairRun below = bonded_pair(Integrator::Gear, 0.9 * limit, 4000);
  const PairRun above = bonded_pair(Integrator::Gear, 1.1 * limit, 200, 10.0);
  const double measured = measured_limit(Integrator::Gear, 0.3, 0.9);
  std::printf("[stability] Gear pair: omega dt limit of the amplification matrix %.5f; dt/tc = 0.9 x limit: amplitude "
              "%.3f (first quarter) %.3e (last); 1.1 x limit: %s after %ld steps; limit measured %.5f, analytic "
              "%.5f\n",
              h_limit, below.max_amp_first, below.max_amp_last, above.broken ? "bond broken" : "grew", above.steps,
              measured, limit);
  EXPECT_FALSE(below.broken);
  EXPECT_LE(below.max_amp_last, below.max_amp_first);  // no growth (Gear damps below its limit)
  EXPECT_LE(below.max_amp_first, 1.5);
  EXPECT_TRUE(above.broken || above.max_amp_last > 10);
  EXPECT_GE(growth_over_half_run(Integrator::Gear, 0, h_limit), 2);
  EXPECT_NEAR(measured / limit, 1, 2e-3);
}

// With viscous normal damping the limits move: the damper's force depends on the
// velocity, which Gear takes from its predictor and Verlet from the half step. For the
// pair (zeta of the pair's own mode) the limits from the linear maps above are, in
// omega dt: Gear 1.094 (zeta 0.1), 0.482 (zeta 0.5), against sqrt(2) undamped; Verlet
// 1.810 (zeta 0.1), 1.236 (zeta 0.5), against 2. As dt / tc: Gear 0.348 and 0.153,
// Verlet 0.576 and 0.393.
// Criterion: the limit measured on the kernels (bisection, as above) equals the linear
// map's within 2e-3 (resolution argument above). (Consequence for packings: Gear with zeta = 0.5 at dt = tc / 10
// exceeds its limit for the packing's highest modes, omega_max ~ 2.5 omega_pair; a
// 64-disk packing then never settles, with kinetic / elastic energy stuck near 0.3.)
struct DampedLimitCase {
  const char* name;
  Integrator scheme;
  double zeta;
};
void PrintTo(const DampedLimitCase& c, std::ostream* os) { *os << c.name; }

class TimeStepLimitDamped : public ::testing::TestWithParam<DampedLimitCase> {};

TEST_P(TimeStepLimitDamped, MeasuredLimitMatchesLinearMap) {
  const DampedLimitCase c = GetParam();
  const double h_limit = damped_limit(c.scheme, c.zeta), limit = h_limit / kPi;
  const double measured = measured_limit(c.scheme, 0.02, 1.0, c.zeta);
  const double g = growth_over_half_run(c.scheme, c.zeta, h_limit);
  std::printf("[stability] %s pair, zeta %.2f: limit omega dt %.5f (dt/tc %.5f) from the linear map, measured dt/tc "
              "%.5f (rel %+.1e); growth over 2000 steps at 1e-3 above %.3g\n", c.scheme == Integrator::Gear ? "Gear" : "Verlet",
              c.zeta, h_limit, limit, measured, measured / limit - 1, g);
  EXPECT_GE(g, 2);
  EXPECT_NEAR(measured / limit, 1, 2e-3);
  if (c.scheme == Integrator::Gear) EXPECT_LT(h_limit, std::sqrt(2.0));  // damping lowers Gear's limit
}

INSTANTIATE_TEST_SUITE_P(
    Schemes, TimeStepLimitDamped,
    ::testing::Values(DampedLimitCase{"Gear_zeta0p1", Integrator::Gear, 0.1},
                      DampedLimitCase{"Gear_zeta0p5", Integrator::Gear, 0.5},
                      DampedLimitCase{"Verlet_zeta0p1", Integrator::Verlet, 0.1},
                      DampedLimitCase{"Verlet_zeta0p5", Integrator::Verlet, 0.5}),
    [](const ::testing::TestParamInfo<DampedLimitCase>& info) { return std::string(info.param.name); });

// ---------------------------------------------------------------------------------
// 3. Size ratio r_max / r_min up to 10: neighbour list against brute force.
// ---------------------------------------------------------------------------------
// Reference: brute_force_pairs (tests/helpers.hpp), all pairs with
// |r_j + h (a, b) - r_i| < r_i + r_j + skin over images a, b in -2..2, as sets of gid
// pairs. Random (overlapping) disks at packing fraction 0.8, in square, sheared,
// generally deformed and narrow (3 bins across) cells. With ratio 10 the bins are sized
// by the largest pair (2 r_max + skin) while most disks are small: a bin holds many
// disks, most candidates are rejected by distance, and a small disk's neighbours are
// found only through the large-disk cutoff of the bins. Criteria: the list
// equals the reference exactly (no pair missing, none extra, none twice); every
// particle's bin is the one its reduced position falls in; each bin is at least one
// cutoff wide along both perpendicular widths (or the direction has a single bin).

struct RatioCase {
  const char* name;
  Mat2 h;
  double ratio;
  int n;
};
void PrintTo(const RatioCase& c, std::ostream* os) { *os << c.name; }

int check_bins(const NeighborList& nl, const Particles& p, const Cell& cell) {
  const Bins& b = nl.bins;
  const real cutoff = 2 * nl.r_max + nl.skin;
  const Vec2 w = cell.widths();
  int bad = 0;
  if (b.nx > 1 && w.x / b.nx < cutoff) ++bad;
  if (b.ny > 1 && w.y / b.ny < cutoff) ++bad;
  auto of = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.of);
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.offsets);
  auto mem = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.members);
  auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.s);
  for (int i = 0; i < p.n; ++i) {
    const int bx = std::min(int(s(i, 0) * b.nx), b.nx - 1), by = std::min(int(s(i, 1) * b.ny), b.ny - 1);
    if (of(i) != bx + b.nx * by) ++bad;
  }
  std::vector<int> count(p.n, 0);
  for (int bin = 0; bin < b.nx * b.ny; ++bin)
    for (int k = off(bin); k < off(bin + 1); ++k) {
      if (of(mem(k)) != bin) ++bad;
      ++count[mem(k)];
    }
  for (int c : count) bad += c != 1;
  return bad;
}

class SizeRatio : public ::testing::TestWithParam<RatioCase> {};

TEST_P(SizeRatio, NeighbourListEqualsBruteForce) {
  const RatioCase c = GetParam();
  const double skin = 0.2;
  // Packing fraction ~0.8 of random (overlapping) disks: dense, every size mixed.
  std::vector<Disk> d = random_disks(c.n, c.h, c.ratio, 4321 + c.n);
  const double scale = std::sqrt(0.8 * c.h.det() / total_disk_area(d));
  for (auto& x : d) x.r *= scale;
  Particles p = make_particles(c.h, d);
  Cell cell;
  cell.h = c.h;
  NeighborList nl;
  nl.skin = real(skin);
  Rng rng(7 + c.n);
  size_t pairs = 0;
  for (int round = 0; round < 3; ++round) {
    build_neighbors(nl, p, cell, round > 0);
    int dup = 0;
    const auto got = list_pairs(nl, p, &dup);
    const auto ref = brute_force_pairs(snapshot(p, c.h), c.h, skin);
    int missing = 0, extra = 0;
    for (const auto& pr : ref) missing += !got.count(pr);
    for (const auto& pr : got) extra += !ref.count(pr);
    EXPECT_EQ(dup, 0);
    EXPECT_EQ(missing, 0) << "round " << round;
    EXPECT_EQ(extra, 0) << "round " << round;
    EXPECT_EQ(check_bins(nl, p, cell), 0) << "round " << round;
    pairs = ref.size();
    // Random moves of up to 2 <d> (many cross the boundary), then a sorted rebuild.
    auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.s);
    const Mat2 hi = c.h.inverse();
    for (int i = 0; i < p.n; ++i) {
      const Vec2 ds = hi * vec(rng.uniform(-2, 2), rng.uniform(-2, 2));
      s(i, 0) += ds.x; s(i, 1) += ds.y;
    }
    Kokkos::deep_copy(p.s, s);
  }
  std::printf("[stability] size ratio %s: %zu pairs, bins %d x %d\n", c.name, pairs, nl.bins.nx, nl.bins.ny);
  EXPECT_GT(pairs, size_t(c.n));
}

INSTANTIATE_TEST_SUITE_P(
    Ratios, SizeRatio,
    ::testing::Values(RatioCase{"Square_ratio2", {20, 0, 0, 20}, 2, 400},
                      RatioCase{"Square_ratio5", {20, 0, 0, 20}, 5, 400},
                      RatioCase{"Square_ratio10", {20, 0, 0, 20}, 10, 400},
                      RatioCase{"Sheared_ratio2", {20, 9, 0, 18}, 2, 400},
                      RatioCase{"Sheared_ratio5", {20, 9, 0, 18}, 5, 400},
                      RatioCase{"Sheared_ratio10", {20, 9, 0, 18}, 10, 400},
                      RatioCase{"Deformed_ratio10", {22, -7, 4, 16}, 10, 400},
                      RatioCase{"Narrow_ratio10", {40, 0, 0, 7}, 10, 300}),
    [](const ::testing::TestParamInfo<RatioCase>& info) { return std::string(info.param.name); });

// ---------------------------------------------------------------------------------
// 4. Cohesion F0 from 0 to 100 <d> sigma0, friction mu from 0 to 10.
// ---------------------------------------------------------------------------------
// (a) A ring of three bonded disks (radii 0.45, 0.5, 0.55 <d>, closed through the
// periodic boundary along x), each contact at its force-free cohesive overlap
// delta_eq = F0 / kn, pulled apart by stretching h11 slowly (damping zeta = 0.5). The
// disks differ, so the affine stretch loads the contacts unequally and the tension has
// to equalise through the disks' motion. A ring is three springs in series: they all
// carry the tension T = -Sigma11 h22 (Love-Weber: Sigma11 = -T sum l / A = -T / h22).
// The law f_n = kn delta - F0 holds the bond while delta >= 0, so the tension at break
// is exactly F0 (delta -> 0+). Criteria: the largest tension before the break equals F0
// within 1 % (the stretch takes 20 time units: dynamic and viscous parts of order
// 1e-3 F0); exactly one bond breaks; the two others, unloaded, settle back at
// delta = F0 / kn within 1e-4 relative. That bound: after the break the three disks form
// a free chain of two bonded contacts (springs kn with dashpots 2 zeta sqrt(kn m_eff)),
// whose slower internal mode has omega^2 >= kn / m_max and, with dashpots close to
// proportional to the springs (gamma = alpha kn, alpha = 2 zeta / omega_pair), a decay
// rate alpha omega^2 / 2 >= zeta omega_low^2 / omega_pair,max, about 0.5 x 32^2 / 51 = 10
// per time unit; from the break (initial amplitude F0 / kn: the tension F0 is released)
// to the measurement the chain has 7 time units (2 more of stretching with the broken
// contact opening, 5 at rest), a residual below e^-50 of F0 / kn. What is left is the
// fixed point kn delta = F0 of the scheme and round-off (|h| eps = 7e-16 in delta, below
// 1e-12 relative at F0 = 1), so 1e-4 is a bound with a wide margin; a cohesive force
// other than F0, a bond that keeps a trace of the broken contact or a wrong m_eff in the
// damper's scale (which slows the decay) would break it. F0 = 0: no bond, no tension
// beyond the damper's pull (2 zeta sqrt(kn m_eff) x the opening speed).
class CohesionRange : public ::testing::TestWithParam<double> {};

TEST_P(CohesionRange, BondedRingBreaksAtF0) {
  const double f0 = GetParam(), kn = 1000, zeta = 0.5;
  const double delta0 = f0 > 0 ? f0 / kn : 1e-3;  // F0 = 0: start slightly pressed
  const double r[3] = {0.45, 0.5, 0.55};
  std::vector<Disk> d(3);
  double x = 1;
  for (int i = 0; i < 3; ++i) {
    d[i] = {x, 5, r[i]};
    x += r[i] + r[(i + 1) % 3] - delta0;
  }
  const double L = x - 1;  // closes the ring: disk 2 touches disk 0's image
  Simulation sim = make_sim({real(L), 0, 0, 10}, d, kn, 0.1);
  sim.model = dem::ModelFlags::none().with_cohesion().with_damping();
  sim.contact.f0 = real(f0); sim.contact.zeta = real(zeta); sim.contact.mu = 0;
  sim.scheme = Integrator::Gear;
  sim.initialize();
  ASSERT_EQ(sim.last.contacts, 3);
  if (f0 > 0) ASSERT_EQ(sim.make_contacts_cohesive(), 3);
  sim.initialize();
  sim.dt = sim.contact_time() / 50;
  // Each contact opens at about v = delta0 / 20 per time unit.
  const double v = delta0 / 20;
  sim.cell.rate.xx = real(3 * v);
  sim.cell.apply_rates();
  double t_max = 0;
  long k = 0, k_break = -1;
  const long k_limit = long(40 / sim.dt);
  for (; k < k_limit; ++k) {
    sim.step();
    const double tension = -double(sim.last.stress_contact.xx) * sim.cell.h.yy;
    if (sim.bonds_broken == 0 && sim.last.contacts == 3) t_max = std::max(t_max, tension);
    if ((f0 > 0 && sim.bonds_broken > 0) || (f0 == 0 && sim.last.contacts < 3)) { k_break = k; break; }
  }
  ASSERT_GE(k_break, 0) << "ring never opened";
  // Keep stretching a little (the broken contact opens further), then hold and settle.
  sim.run(long(2 / sim.dt));
  sim.cell.rate.xx = 0;
  sim.cell.apply_rates();
  sim.run(long(5 / sim.dt));
  const Snapshot sn = snapshot(sim.p, sim.cell.h);
  std::vector<double> overlaps;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3;
    overlaps.push_back(sn.radius[a] + sn.radius[b] - norm(branch(sim.cell.h, sn.s[a], sn.s[b])));
  }
  std::sort(overlaps.begin(), overlaps.end());
  std::printf("[stability] cohesion F0 = %g: opened after %.2f time units, max tension %.6g (F0 %g), bonds broken %ld, "
              "remaining overlaps %.10g %.10g (F0/kn %.6g, rel err %.1e %.1e)\n",
              f0, (k_break + 1) * double(sim.dt), t_max, f0, sim.bonds_broken, overlaps[1], overlaps[2], f0 / kn,
              f0 > 0 ? overlaps[1] / (f0 / kn) - 1 : 0.0, f0 > 0 ? overlaps[2] / (f0 / kn) - 1 : 0.0);
  if (f0 > 0) {
    EXPECT_NEAR(t_max / f0, 1, 0.01);
    EXPECT_EQ(sim.bonds_broken, 1);
    EXPECT_EQ(sim.last.cohesive, 2);
    EXPECT_LT(overlaps[0], 0);
    EXPECT_NEAR(overlaps[1] / (f0 / kn), 1, 1e-4);
    EXPECT_NEAR(overlaps[2] / (f0 / kn), 1, 1e-4);
  } else {
    const double m_max = disk_mass(0.55), m_eff = m_max / 2;  // the largest m_eff bounds the damper
    EXPECT_LE(t_max, 2 * zeta * std::sqrt(kn * m_eff) * v * 1.5);
    EXPECT_EQ(sim.bonds_broken, 0);
    EXPECT_EQ(sim.last.cohesive, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(F0, CohesionRange, ::testing::Values(0.0, 1.0, 10.0, 100.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "F0_" + std::to_string(int(info.param));
                         });

// (b) Stick-slip threshold. A column of three equal disks along y, closed through the
// periodic boundary, pressed at overlap delta = 1e-4 (f_el = 0.1), sheared by h12 at a
// constant rate (rotation off, so the contacts cannot roll). By symmetry the disks stay
// at rest in reduced space and every contact sees the same tangential displacement
// u(t) = h12(t) / 3. Coulomb on the elastic part: f_t = -kt u while kt u < mu f_el, then
// |f_t| = mu f_el (slide). Criteria: before the threshold |f_t| = kt u within 1e-6
// (the contact normal tilts by u / <d> <= 2e-3, so the increments along t differ from
// du by a relative 1 - cos < 2e-6); |f_t| never exceeds mu f_el (1e-12); after it
// |f_t| = mu f_el (1e-12); slip starts where kt u = mu f_el(u) within one step's
// displacement (f_el falls as the tilting contact opens by u^2 / 2); mu = 0: f_t = 0.
class FrictionRange : public ::testing::TestWithParam<double> {};

TEST_P(FrictionRange, StickSlipAtMuTimesNormalForce) {
  const double mu = GetParam(), kn = 1000, kt = 1000, delta = 1e-4, r = 0.5, a = 2 * r - delta;
  std::vector<Disk> d(3);
  for (int i = 0; i < 3; ++i) d[i] = {5, (i + 0.5) * a, r};
  Simulation sim = make_sim({10, 0, 0, real(3 * a)}, d, kn, 0.1);
  sim.contact.kt = real(kt);
  sim.model = dem::ModelFlags::none().with_friction();
  sim.contact.mu = real(mu); sim.contact.zeta = 0;
  sim.scheme = Integrator::Verlet;
  sim.initialize();
  ASSERT_EQ(sim.last.contacts, 3);
  sim.dt = sim.contact_time() / 50;
  // Slip onset: kt u = mu kn delta(u), delta(u) = 2 r - sqrt(a^2 + u^2) (the contact
  // tilts as the cell shears; up to 0.5 % less overlap at mu = 10). Fixed point.
  double u_star = mu * kn * delta / kt;
  for (int it = 0; it < 50; ++it) u_star = mu * kn * (2 * r - std::sqrt(a * a + u_star * u_star)) / kt;
  const double u_end = std::max(2 * mu * delta * kn / kt, 5 * delta);
  const long steps = 2000;
  const double du = u_end / steps;                  // tangential displacement per step
  sim.cell.rate.xy = real(3 * du / sim.dt);
  sim.cell.apply_rates();
  double worst_stick = 0, worst_over = 0, worst_slide = 0, u_onset = -1;
  for (long k = 1; k <= steps; ++k) {
    sim.step();
    const double u = double(sim.cell.h.xy) / 3;
    const PairState st = pair_state(sim.nl, sim.p, 0, 1);
    const Snapshot sn = snapshot(sim.p, sim.cell.h);
    const double fel = kn * (2 * r - norm(branch(sim.cell.h, sn.s[0], sn.s[1])));
    const double ft = std::abs(st.ft), limit = mu * fel;
    if (mu == 0) { worst_over = std::max(worst_over, ft); continue; }
    worst_over = std::max(worst_over, (ft - limit) / limit);
    if (kt * u < limit * (1 - 1e-9) && u + du < u_star) {
      worst_stick = std::max(worst_stick, std::abs(ft / (kt * u) - 1));
    } else if (u > u_star + 2 * du) {
      worst_slide = std::max(worst_slide, std::abs(ft / limit - 1));
    }
    if (u_onset < 0 && ft >= limit * (1 - 1e-12)) u_onset = u;
  }
  std::printf("[stability] friction mu = %g: slip onset at u = %.6g (mu f_el / kt = %.6g), stick |ft/(kt u)-1| %.1e, "
              "slide |ft/(mu f_el)-1| %.1e, max over the limit %.1e\n",
              mu, u_onset, u_star, worst_stick, worst_slide, worst_over);
  if (mu == 0) {
    EXPECT_EQ(worst_over, 0);
    return;
  }
  EXPECT_LT(worst_stick, 1e-6);
  EXPECT_LT(worst_slide, 1e-12);
  EXPECT_LT(worst_over, 1e-12);
  EXPECT_NEAR(u_onset, u_star, 1.01 * du);
}

INSTANTIATE_TEST_SUITE_P(Mu, FrictionRange, ::testing::Values(0.0, 0.5, 2.0, 10.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           const int tenth = int(std::lround(10 * info.param));
                           return "mu_" + std::to_string(tenth / 10) + "p" + std::to_string(tenth % 10);
                         });

// (c) The 64-disk packing at kappa = 1000 with every contact bonded, cohesion F0 and
// friction mu switched on (rotation, damping zeta = 0.1), then sheared (h12 at a rate
// of 5e-3 h22 per time unit for 2 time units: shear strain 1 %, with the diagonal
// stress-controlled at sigma0), sheared back to h12 = 0, and re-settled at sigma0 with
// the app's compression cell.
// The shear mobilises friction: a contact's tangential displacement is of order the shear
// strain times <d>, 1e-2, so kt u ~ 10 sigma0 <d>, against mu f_el ~ mu (F0 + a few
// sigma0 <d>): at mu = 1 many contacts slide. Criteria, over F0 in {0, 1, 10, 100} x mu
// in {0, 1, 10}: state finite throughout; the app's equilibrium criteria reached after
// the shear (cohesion pulls the contacts to delta ~ F0 / kn and the cell re-adjusts;
// friction adds no instability at dt = tc / 10 although a sticking contact with rotation
// is stiffer than the normal spring: omega_t = sqrt(kt (1/m_eff + r_i^2/J_i + r_j^2/J_j))
// = sqrt(3) omega_n for equal disks, still below the Gear limit); the largest overlap
// stays below 2 (F0 + 10 sigma0 <d>) / kn relative to r_min: a bonded contact at rest
// carries f_el = F0 + its share of the confining stress (a few sigma0 <d>), and a contact
// that closes as the bonds pull the packing together is held by the bonds around it, at
// most about F0 more (measured: 0.31 radii at F0 = 100, bound 0.58). Friction, checked
// every 10 steps of the shear and at the settled state, on every contact, from the host
// geometry: |f_t| <= mu kn delta (Coulomb on the elastic part; delta is taken where the
// scheme evaluated the force, which differs from the current one by at most
// |delta'| dt: that is the tolerance); mu = 0: f_t = 0 exactly; mu = 1: some contacts
// reach the limit (|f_t| >= mu kn (delta - |delta'| dt)) during the shear, and the
// settled packing keeps tangential forces (sum |f_t| > 1 % of sum f_el). A limit taken
// on the net normal force f_el - F0 (or with the damper) would leave bonded contacts short
// of mu f_el; a spring reset by the shear or dropped on re-settling gives no mobilisation.
struct FrictionState {
  int contacts = 0, at_limit = 0;
  double sum_ft = 0, sum_fel = 0, max_ft = 0, worst_over = 0;  // worst_over: max (|f_t| - upper limit) / mu f_el
};

FrictionState friction_state(const Simulation& sim) {
  auto pi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.pair_i);
  auto pj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.pair_j);
  auto ft = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.ft);
  auto touch = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.touching);
  auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.s);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.v);
  auto r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.radius);
  const Mat2 h = sim.cell.h, hd = sim.cell.hd;
  const double kn = sim.contact.kn, mu = sim.contact.mu, dt = sim.dt;
  FrictionState out;
  for (int k = 0; k < sim.nl.n_pairs; ++k) {
    if (!touch(k)) continue;
    const int i = pi(k), j = pj(k);
    const Vec2 ds = min_image(Vec2{s(j, 0) - s(i, 0), s(j, 1) - s(i, 1)});
    const Vec2 l = h * ds;
    const Vec2 ldot = h * Vec2{v(j, 0) - v(i, 0), v(j, 1) - v(i, 1)} + hd * ds;
    const double d = norm(l), delta = r(i) + r(j) - d;
    const double fel = kn * delta, tol = kn * std::abs(dot(l, ldot) / d) * dt;
    const double f = std::abs(double(ft(k)));
    ++out.contacts;
    out.sum_ft += f;
    out.sum_fel += fel;
    out.max_ft = std::max(out.max_ft, f);
    if (mu > 0) {
      if (f >= mu * (fel - tol)) ++out.at_limit;
      out.worst_over = std::max(out.worst_over, (f - mu * (fel + tol)) / (mu * fel));
    }
  }
  return out;
}

class CohesionFrictionPacking : public ::testing::TestWithParam<double> {};

TEST_P(CohesionFrictionPacking, SettlesFiniteAcrossMu) {
  const double f0 = GetParam(), kn = 1000;
  Simulation base = packing_chain({1e3}, [](double, Simulation&, const SettleResult&) {});
  const Snapshot sn0 = snapshot(base.p, base.cell.h);
  const double r_min = *std::min_element(sn0.radius.begin(), sn0.radius.end());
  for (double mu : {0.0, 1.0, 10.0}) {
    SCOPED_TRACE("mu = " + std::to_string(mu));
    // A fresh copy of the settled packing (Simulation's views would be shared): same
    // cell and parameters, particles rebuilt from the real-space state, at rest.
    Simulation sim = base;
    {
      std::vector<Disk> d(base.p.n);
      for (int g = 0; g < base.p.n; ++g) {
        const Vec2 xr = base.cell.h * sn0.s[g];
        d[g] = {xr.x, xr.y, sn0.radius[g]};
      }
      sim.p = make_particles(base.cell.h, d);
      sim.nl = NeighborList();
      sim.nl.skin = base.nl.skin;
    }
    sim.model = dem::ModelFlags::none().with_friction().with_cohesion(f0 > 0).with_rotation().with_damping();
    sim.contact.mu = real(mu); sim.contact.f0 = real(f0); sim.contact.zeta = 0.1;
    sim.bonds_broken = 0;
    sim.initialize();
    sim.make_contacts_cohesive();
    sim.initialize();
    sim.dt = sim.contact_time() / 10;
    // Shear: h12 strain-controlled at +5e-3 h22 per time unit for 2 time units, then back
    // at -5e-3 h22 for 2 (the same increments: h12 returns to 0 up to round-off, so the
    // cell is diagonal again; in a sheared cell the law's equilibrium would be
    // (Sigma11 - sigma0) h22 = Sigma12 h12, not Sigma11 = sigma0).
    const real shear_rate = real(5e-3 * sim.cell.h.yy);
    const long shear_steps = long(2 / sim.dt);
    int max_at_limit = 0;
    double max_ft = 0;
    bool finite = true;
    for (int phase = 0; phase < 2 && finite; ++phase) {
      sim.cell.rate.xy = phase == 0 ? shear_rate : -shear_rate;
      sim.cell.apply_rates();
      for (long k = 1; k <= shear_steps; ++k) {
        sim.step();
        if (!finite_state(sim)) { finite = false; break; }
        if (k % 10) continue;
        const FrictionState fs = friction_state(sim);
        max_at_limit = std::max(max_at_limit, fs.at_limit);
        max_ft = std::max(max_ft, fs.max_ft);
      }
    }
    sim.cell.rate.xy = 0;
    sim.cell.apply_rates();
    EXPECT_LT(std::abs(sim.cell.h.xy), 1e-12 * sim.cell.h.yy);
    const SettleResult r = settle(sim, 1.0, 60000);
    // Coulomb at the settled state (at rest: the geometry is the evaluated one; while
    // shearing, a bond's release changes the acceleration by F0 / m between prediction
    // and correction, moving a contact's delta by up to c0 dt^2 F0 / (2 m), which can
    // exceed a nearly open contact's own overlap).
    const FrictionState fs = friction_state(sim);
    const double worst_over = fs.worst_over;
    max_ft = std::max(max_ft, fs.max_ft);
    std::printf("[stability] packing F0 = %g, mu = %g, sheared 1 %% and back: %s after %ld steps, |S/s0-1| %.1e, ke/el %.1e, "
                "unb %.1e, max rel overlap %.4f (bound %.4f), %d cohesive, %ld broken; friction: up to %d contacts at "
                "the limit while shearing, %d settled, sum |ft| / sum f_el %.3f, max over the limit %.1e\n",
                f0, mu, r.converged ? "settled" : "NOT settled", r.steps, r.stress_err, r.ke_ratio, r.unbalanced,
                r.max_rel_overlap, 2 * (f0 + 10) / kn / r_min, sim.last.cohesive, sim.bonds_broken, max_at_limit,
                fs.at_limit, fs.sum_ft / fs.sum_fel, worst_over);
    EXPECT_TRUE(finite);
    EXPECT_TRUE(r.finite);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.max_rel_overlap, 2 * (f0 + 10) / kn / r_min);
    if (mu == 0) {
      EXPECT_EQ(max_ft, 0);
    } else {
      EXPECT_LE(worst_over, 0);
      EXPECT_GT(fs.sum_ft, 0.01 * fs.sum_fel);
      if (mu == 1) EXPECT_GT(max_at_limit, 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(F0, CohesionFrictionPacking, ::testing::Values(0.0, 1.0, 10.0, 100.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "F0_" + std::to_string(int(info.param));
                         });

// ---------------------------------------------------------------------------------
// 5. Fast (I = 1e-1) and very slow (I = 1e-6) biaxial loading.
// ---------------------------------------------------------------------------------
// The 64-disk packing at kappa = 1000, bonded (F0 = 1), mu = 0.5, zeta = 0.1, settled at
// sigma0 with the cohesion on (as the app does), then loaded as in the app: h11 shrinks
// at I h11(0) per time unit, h22 is stress-controlled at sigma0 with the app's loading
// cell (m_h = 0.002 M, no cell damping). The cell law m_h h22'' = h11 (Sigma22 - sigma0)
// makes the control error the cell's inertia, and integrated over the run
//   int h11 (Sigma22 - sigma0) dt = m_h Delta(h22'),
// so the time-averaged error is m_h Delta(h22') / (h11 T) <= 2 m_h max|h22'| / (h11 T).
// Criteria:
//  - both: state finite; largest overlap < 0.1 radii;
//  - I = 1e-6 (quasi-static, strain 5e-5, T = 50): max |Sigma22 / sigma0 - 1| < 1e-3
//    over the run (the stress fluctuations of a slowly strained 64-disk packing; the
//    app's paper sample keeps 0.4 % at I = 1e-4); kinetic / elastic energy < 1e-6
//    (quasi-static: velocities of order I <d> sqrt(sigma0 / rho) times a fluctuation
//    factor, KE / E_el ~ (I x 100)^2 kappa ~ 1e-5 at most, measured far below);
//  - I = 1e-1 (dynamic, strain 5e-2, T = 0.5): the identity holds within 1 % of
//    int h11 |Sigma22 - sigma0| dt (the scheme integrates the control law consistently
//    through a violent transient; at I = 1e-6 the error integral is so small, 6e-5, that
//    the per-step O(dt^2) terms of the Gear update dominate it, so it is not checked
//    there); the mean error is within the identity's bound 2 m_h max|h22'| / (h11 T)
//    and below 20 %; the lateral stress never drops to
//    zero (max |Sigma22 / sigma0 - 1| < 1: the cell keeps confining the sample); the
//    kinetic energy is no longer negligible (that is the dynamic regime): KE / E_el > 1e-4.
struct LoadingRun {
  double mean_err = 0, max_err = 0, max_ke_ratio = 0, max_rel_overlap = 0, bound = 0;
  // int h11 (S22 - s0) dt, int h11 |S22 - s0| dt, m_h Delta h22', max |h22' / h22|
  double impulse = 0, abs_impulse = 0, momentum = 0, max_lateral_rate = 0;
  bool finite = true;
  long steps = 0;
};

LoadingRun biaxial_loading(double inertial_number, double strain) {
  Simulation sim = packing_chain({1e3}, [](double, Simulation&, const SettleResult&) {});
  sim.model = dem::ModelFlags::all();
  sim.contact.mu = 0.5; sim.contact.f0 = 1; sim.contact.zeta = 0.1;
  sim.initialize();
  sim.make_contacts_cohesive();
  sim.initialize();
  settle(sim, 1.0, 60000);
  // Loading starts from the equilibrium at rest: settle() stops at kinetic / elastic
  // < 1e-5, which a rattler's leftover motion can nearly use up, and that is not what
  // the loading criteria measure.
  quench(sim);
  const double h11_0 = sim.cell.h.xx;
  protocol::Stage load = settle_stage(0.002, 0.0, 1);  // the app's loading cell: xx at the rate
  load.xx = {protocol::Axis::Mode::Rate, inertial_number};
  protocol::RunState run = run_state(sim);
  protocol::Protocol(sim, run, protocol::Units{}, 0).set_cell_control(load);
  sim.initialize();
  LoadingRun out;
  double err_sum = 0;
  long n = 0;
  const double hd22_0 = sim.cell.hd.yy;
  while (1 - sim.cell.h.xx / h11_0 < strain) {
    sim.step();
    ++n;
    const double s22 = sim.last.stress().yy;
    if (!std::isfinite(s22) || !finite_state(sim)) { out.finite = false; break; }
    err_sum += s22 - 1;
    out.impulse += double(sim.cell.h.xx) * (s22 - 1) * double(sim.dt);
    out.abs_impulse += double(sim.cell.h.xx) * std::abs(s22 - 1) * double(sim.dt);
    out.max_lateral_rate = std::max(out.max_lateral_rate, std::abs(double(sim.cell.hd.yy / sim.cell.h.yy)));
    out.max_err = std::max(out.max_err, std::abs(s22 - 1));
    if (n % 50 == 0) {
      const Energies e = energies(sim.p, sim.nl, sim.cell, sim.contact);
      out.max_ke_ratio = std::max(out.max_ke_ratio, double(e.kinetic_translation + e.kinetic_rotation) / e.elastic);
      out.max_rel_overlap = std::max(out.max_rel_overlap, double(max_relative_overlap(sim.p, sim.nl, sim.cell)));
    }
  }
  out.steps = n;
  out.momentum = double(sim.cell.mass) * (sim.cell.hd.yy - hd22_0);
  out.mean_err = std::abs(err_sum / n);
  const double T = n * double(sim.dt);
  // From the identity: |mean error| <= m_h 2 max|h22'| / (h11 T).
  out.bound = sim.cell.mass * 2 * out.max_lateral_rate * sim.cell.h.yy / (sim.cell.h.xx * T);
  return out;
}

TEST(Loading, VerySlowIsQuasiStatic) {
  const LoadingRun r = biaxial_loading(1e-6, 5e-5);
  std::printf("[stability] loading I = 1e-6: %ld steps, mean |S22/s0-1| %.2e, max %.2e, max ke/el %.2e, "
              "max rel overlap %.4f; int h11 (S22-s0) dt %.4e, m_h dh22' %.4e (int |.| %.3e)\n", r.steps, r.mean_err, r.max_err, r.max_ke_ratio,
              r.max_rel_overlap, r.impulse, r.momentum, r.abs_impulse);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.max_err, 1e-3);
  EXPECT_LT(r.max_ke_ratio, 1e-6);
  EXPECT_LT(r.max_rel_overlap, 0.1);
}

TEST(Loading, FastKeepsLateralStress) {
  const LoadingRun r = biaxial_loading(1e-1, 5e-2);
  std::printf("[stability] loading I = 1e-1: %ld steps, mean |S22/s0-1| %.2e (bound %.2e), max %.2e, max ke/el %.2e, "
              "max rel overlap %.4f; int h11 (S22-s0) dt %.4e, m_h dh22' %.4e (int |.| %.3e), max |eps22'| %.3e\n", r.steps, r.mean_err, r.bound,
              r.max_err, r.max_ke_ratio, r.max_rel_overlap, r.impulse, r.momentum, r.abs_impulse, r.max_lateral_rate);
  EXPECT_TRUE(r.finite);
  EXPECT_LE(std::abs(r.impulse - r.momentum), 0.01 * r.abs_impulse);
  EXPECT_LE(r.mean_err, r.bound);
  EXPECT_LT(r.mean_err, 0.2);
  EXPECT_LT(r.max_err, 1.0);
  EXPECT_GT(r.max_ke_ratio, 1e-4);
  EXPECT_LT(r.max_rel_overlap, 0.1);
}

// ---------------------------------------------------------------------------------
// 6. Long undamped, frictionless run: 1e6 velocity-Verlet steps.
// ---------------------------------------------------------------------------------
// A compressed triangular crystal of 4 x 4 equal disks (spacing a = 0.98 <d>: every
// nearest-neighbour contact at overlap 0.02, next neighbours sqrt(3) a apart, far from
// touching) with random velocities of rms 0.05 (displacements ~ v / omega ~ 1e-3, far
// below the overlap): no contact opens or closes in the run, so the force field is
// smooth (the linear spring's kink at delta = 0 is never crossed) and the system is
// Hamiltonian, H = KE + sum kn delta^2 / 2. Velocity Verlet is symplectic and
// time-reversible: by backward error analysis it conserves a shadow Hamiltonian
// H + O(dt^2) over exponentially long times, so the energy error oscillates without
// drift; its size per normal mode is at most (omega dt)^2 / 4 of the mode's energy,
// with omega_max = 2 sqrt(z kn / m) (Gershgorin, z = 6).
// Criteria over 1e6 steps at dt = tc / 50 (omega_max dt = 0.218: bound 1.2e-2; 2e4
// contact times), errors relative to the vibrational energy E_vib = E0 - the static
// (prestress) energy 3 N kn (2r - a)^2 / 2: |E(t) - E0| / E_vib <= (omega_max dt)^2 / 4
// at every check (every 1000 steps); the secular part, the least-squares slope of E(t)
// times the run length, below a hundredth of that (the slope's statistical noise from
// the bounded oscillation is ~ 0.1 x its rms over 1000 samples, far below; an O(dt)
// integrator or a non-conservative force, e.g. a history term or a force that depends
// on the pair order, drifts linearly); the 48 contacts never change.
// (Collisional runs, where contacts open and close, are in tests/test_energy.cpp: there
// each crossing of the kink adds an O((omega dt)^2) error of random sign, so the error
// performs a slow random walk: 7e-4 after 3e5 steps of tc / 100 for 16 disks.)
TEST(LongRun, VerletEnergyBoundedWithoutDriftOverMillionSteps) {
  const int nx = 4, ny = 4;
  const double r = 0.5, a = 0.98, ay = a * std::sqrt(3.0) / 2;
  const Mat2 h{real(nx * a), 0, 0, real(ny * ay)};
  Rng rng(8675309);
  std::vector<Disk> d;
  double px = 0, py = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      Disk x{(i + 0.25 + 0.5 * (j % 2)) * a, (j + 0.5) * ay, r, rng.uniform(-1, 1), rng.uniform(-1, 1)};
      px += x.vx; py += x.vy;
      d.push_back(x);
    }
  double v2 = 0;
  for (auto& x : d) { x.vx -= px / d.size(); x.vy -= py / d.size(); v2 += x.vx * x.vx + x.vy * x.vy; }
  for (auto& x : d) { x.vx *= 0.05 / std::sqrt(v2 / d.size()); x.vy *= 0.05 / std::sqrt(v2 / d.size()); }
  Simulation sim = make_sim(h, d, 1000, 0.3);
  sim.model = dem::ModelFlags::none();
  sim.contact.zeta = 0; sim.contact.mu = 0;
  sim.scheme = Integrator::Verlet;
  sim.initialize();
  ASSERT_EQ(sim.last.contacts, 3 * nx * ny);
  sim.dt = sim.contact_time() / 50;
  // Errors relative to the vibrational energy: E0 minus the crystal's static elastic
  // energy 3 N kn (1 - a)^2 / 2 (the prestress, which the vibration does not involve).
  const double e_static = 3 * nx * ny * 0.5 * double(sim.contact.kn) * (2 * r - a) * (2 * r - a);
  const double e_tot0 = energies(sim.p, sim.nl, sim.cell, sim.contact).total(), e0 = e_tot0 - e_static;
  ASSERT_GT(e0, 0.01);
  const long steps = 1000000, every = 1000;
  std::vector<double> e_rel;
  e_rel.reserve(steps / every);
  int contacts_min = 1 << 30, contacts_max = 0;
  for (long k = 1; k <= steps; ++k) {
    sim.step();
    contacts_min = std::min(contacts_min, sim.last.contacts);
    contacts_max = std::max(contacts_max, sim.last.contacts);
    if (k % every == 0) e_rel.push_back((energies(sim.p, sim.nl, sim.cell, sim.contact).total() - e_tot0) / e0);
  }
  const double m = disk_mass(r);
  const double w_dt = 2 * std::sqrt(6 * double(sim.contact.kn) / m) * sim.dt;
  const double bound = w_dt * w_dt / 4;
  double max_dev = 0;
  for (double x : e_rel) max_dev = std::max(max_dev, std::abs(x));
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double nn = double(e_rel.size());
  for (size_t i = 0; i < e_rel.size(); ++i) {
    const double t = double(i) / nn;
    sx += t; sy += e_rel[i]; sxx += t * t; sxy += t * e_rel[i];
  }
  const double drift = (nn * sxy - sx * sy) / (nn * sxx - sx * sx);
  std::printf("[stability] long run: %ld Verlet steps (dt = tc/50, %.0f contact times), contacts %d..%d, "
              "max |dE|/E_vib %.3e, secular drift %.3e, bound %.3e (omega_max dt %.3f; E_vib %.4f of E0 %.4f)\n",
              steps, steps / 50.0, contacts_min, contacts_max, max_dev, drift, bound, w_dt, e0, e_tot0);
  EXPECT_EQ(contacts_min, 3 * nx * ny);
  EXPECT_EQ(contacts_max, 3 * nx * ny);
  EXPECT_LE(max_dev, bound);
  EXPECT_LE(std::abs(drift), bound / 100);
}

}  // namespace
