// Normal impact of two disks with the linear spring-dashpot law.
//
// While in contact the relative normal coordinate delta obeys
//   m_eff delta'' = -kn delta - gamma delta',  gamma = 2 zeta sqrt(kn m_eff),
// (the normal force is not clipped at zero, so this holds until delta returns to 0).
// From delta(0) = 0, delta'(0) = v0 the contact lasts half a damped period and the
// separation speed is v0 times the decay over that half period:
//   t_c = pi / (omega0 sqrt(1 - zeta^2)),  e = exp(-zeta pi / sqrt(1 - zeta^2)),
//   omega0 = sqrt(kn / m_eff).
// dt = contact_time / 200, so h = omega0 dt <= pi / 200 = 0.0157 (equal disks; smaller for
// unequal ones, whose m_eff exceeds half the smallest mass).
//
// Restitution, to 0.5 %: the damping force -gamma v_n jumps from 0 to gamma v0 when the
// contact closes (and back when it opens), at a time a fixed step does not resolve, so
// the impulse is off by O(gamma v0 dt) relative to m_eff v0: a relative error of order
// zeta h <= 0.3 pi / 200 = 4.7e-3.
//
// Duration, per scheme. In a linear system the duration does not depend on the entry
// speed, so that first-order impulse error does not enter it; what does:
//  - the switch-on and switch-off of the force inside a step: the acceleration jumps by
//    2 zeta omega0 v at the crossing, which shifts the discrete trajectory by
//    O(zeta omega0 v dt^2) in position (time shift zeta omega0 dt^2) and the velocity by
//    up to 2 zeta omega0 v dt where delta is at most v dt (phase shift 2 zeta h^2); with
//    the linear interpolation of the crossing between two steps (the in-contact side
//    curves with delta'' = -2 zeta omega0 v at the crossing: time error <= zeta omega0
//    dt^2) at most 3 zeta h^2 / omega0 per end, i.e. a relative error
//      E_end = 6 zeta h^2 / pi  (both ends; 2.4e-5 at zeta 0.05, 1.4e-4 at zeta 0.3);
//  - each scheme's error on the linear damped oscillator, from its one-step matrix:
//    Gear: the principal root's frequency error is O(h^4) (4e-8 here: see
//    test_integrator_order.cpp), with the damper at the predicted (third-order) velocity;
//    Gear's bound is E_end + h^4.
//    Velocity Verlet evaluates the damper at the half-step velocity v(t - dt/2), a first-
//    order delay: the modified equation (m_eff - gamma dt/2) delta'' = -kn delta - gamma
//    delta' has omega0 -> omega0 (1 + zeta h / 2) and t_c shorter by about zeta h / 2
//    (2.4e-3 at zeta 0.3), plus its undamped phase error -h^2 / 24. The test computes the
//    exact discrete duration pi dt / theta from the eigenvalues r e^(+-i theta) of the
//    scheme's one-step matrix on this oscillator (the discrete solution is
//    r^n sin(n theta + phi): consecutive zeros pi / theta steps apart) and requires the
//    measured duration within E_end of it, and the error against the analytic t_c below
//    |pi dt / theta / t_c - 1| + E_end.
// A damping coefficient off by a factor 2 changes t_c by 19 % at zeta 0.3, a wrong m_eff
// by 10 % or more; Verlet's damper taken at the full-step velocity would remove its
// zeta h / 2 shift (2.4e-3, 17 times E_end).
//
// The head-on impact with friction and rotation on (NormalImpactFrictional) checks at
// every step that no tangential force, torque or spin appears.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "helpers.hpp"
#include "stability.hpp"

using namespace dem;
using namespace dem::test;

namespace {

struct Impact {
  double e = 0, tc = 0;              // measured
  double e_exact = 0, tc_exact = 0;  // analytic
  double h = 0, w0 = 0, dt = 0;      // omega0 dt, omega0, dt
  int contacts_seen = 0;
  // Largest |f_t|, |torque|, |omega| over every step (both disks).
  double max_ft = 0, max_torque = 0, max_spin = 0;
};

// Duration pi dt / theta of the contact in the discrete dynamics of velocity Verlet on
// delta'' = -omega0^2 delta - 2 zeta omega0 delta' (damper at the half-step velocity):
// the one-step matrix on (delta, v, a) has eigenvalues 0 and r e^(+-i theta), roots of
// lambda^2 - T lambda + S, T its trace and S the sum of its principal 2 x 2 minors.
double verlet_discrete_duration(double w0, double zeta, double dt) {
  using S3 = std::array<double, 3>;
  auto step = [&](S3 x) {
    x[1] += dt / 2 * x[2];
    x[0] += dt * x[1];
    x[2] = -w0 * w0 * x[0] - 2 * zeta * w0 * x[1];
    x[1] += dt / 2 * x[2];
    return x;
  };
  double m[3][3];
  for (int j = 0; j < 3; ++j) {
    S3 e{};
    e[j] = 1;
    const S3 c = step(e);
    for (int i = 0; i < 3; ++i) m[i][j] = c[i];
  }
  const double T = m[0][0] + m[1][1] + m[2][2];
  const double S = m[0][0] * m[1][1] - m[0][1] * m[1][0] + m[0][0] * m[2][2] - m[0][2] * m[2][0] +
                   m[1][1] * m[2][2] - m[1][2] * m[2][1];
  const double theta = std::acos(T / (2 * std::sqrt(S)));
  return kPi * dt / theta;
}

// dt_fraction: dt / contact_time; shift: added to the initial gap, in steps' travel (the
// phase of the contact's start within a step).
Impact run_impact(double zeta, double r1, double r2, Integrator scheme, bool friction_rotation = false,
                  double dt_fraction = 1.0 / 200, double shift = 0) {
  const double L = 20, v0 = 1.0;  // approach speed v0
  const auto disks = [&](double g) {
    std::vector<Disk> d(2);
    d[0] = {8.0, 10.0, r1, 0.5 * v0, 0, 0};
    d[1] = {8.0 + r1 + r2 + g, 10.0, r2, -0.5 * v0, 0, 0};
    return d;
  };
  Simulation sim = make_sim({real(L), 0, 0, real(L)}, disks(0.05));
  const double gap = 0.05 + shift * v0 * double(sim.contact_time()) * dt_fraction;
  if (shift != 0) sim = make_sim({real(L), 0, 0, real(L)}, disks(gap));
  sim.contact.zeta = real(zeta);
  sim.contact.mu = 0.5;
  sim.model = dem::ModelFlags::none().with_friction(friction_rotation).with_rotation(friction_rotation).with_damping();
  sim.scheme = scheme;
  sim.initialize();
  sim.dt = real(sim.contact_time() * dt_fraction);

  const double m1 = disk_mass(r1), m2 = disk_mass(r2), meff = m1 * m2 / (m1 + m2);
  const double w0 = std::sqrt(sim.contact.kn / meff);
  Impact out;
  out.tc_exact = kPi / (w0 * std::sqrt(1 - zeta * zeta));
  out.h = w0 * sim.dt;
  out.w0 = w0;
  out.dt = sim.dt;
  out.e_exact = std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta));

  const Mat2 h = sim.cell.h;
  auto overlap_and_vn = [&](double& delta, double& vn) {
    const Snapshot sn = snapshot(sim.p, h);
    const Vec2 l = branch(h, sn.s[0], sn.s[1]);
    const double dist = norm(l);
    const Vec2 n = (real(1) / real(dist)) * l;
    delta = r1 + r2 - dist;
    vn = dot(h * (sn.v[1] - sn.v[0]), n);  // > 0: separating
  };

  double delta_prev, vn;
  overlap_and_vn(delta_prev, vn);
  const double vn_before = vn;
  double t_on = -1, t_off = -1;
  const long max_steps = long(10 * (gap / v0 + out.tc_exact) / sim.dt);
  long after = 0;
  for (long k = 0; k < max_steps; ++k) {
    sim.step();
    if (sim.last.contacts > 0) ++out.contacts_seen;
    {
      const Snapshot sn = snapshot(sim.p, h);
      const PairState st = pair_state(sim.nl, sim.p, 0, 1);
      out.max_ft = std::max(out.max_ft, std::abs(st.ft));
      for (int g = 0; g < 2; ++g) {
        out.max_torque = std::max(out.max_torque, std::abs(sn.torque[g]));
        out.max_spin = std::max(out.max_spin, std::abs(sn.omega[g]));
      }
    }
    double delta;
    overlap_and_vn(delta, vn);
    // Zero crossings of delta, linearly interpolated between steps.
    if (t_on < 0 && delta_prev < 0 && delta >= 0)
      t_on = sim.time - sim.dt * delta / (delta - delta_prev);
    if (t_on >= 0 && t_off < 0 && delta_prev >= 0 && delta < 0)
      t_off = sim.time - sim.dt * (-delta) / (delta_prev - delta);
    delta_prev = delta;
    if (t_off >= 0 && ++after > 20) break;  // a few free-flight steps for Gear to settle
  }
  EXPECT_GT(t_on, 0) << "no contact";
  EXPECT_GT(t_off, 0) << "contact never ended";
  out.tc = t_off - t_on;
  out.e = vn / -vn_before;
  return out;
}

struct ImpactCase {
  double zeta, r1, r2;
  Integrator scheme;
};

// Short gtest printout of a case (instead of a byte dump).
void PrintTo(const ImpactCase& c, std::ostream* os) {
  *os << (c.scheme == Integrator::Gear ? "Gear" : "Verlet") << " zeta=" << c.zeta << " r=" << c.r1 << "," << c.r2;
}

class NormalImpact : public ::testing::TestWithParam<ImpactCase> {};

TEST_P(NormalImpact, RestitutionAndDurationMatchDampedOscillator) {
  const ImpactCase c = GetParam();
  const Impact im = run_impact(c.zeta, c.r1, c.r2, c.scheme);
  const double e_err = std::abs(im.e / im.e_exact - 1), t_err = im.tc / im.tc_exact - 1;
  const double e_end = 6 * c.zeta * im.h * im.h / kPi;
  RecordProperty("restitution_rel_error", std::to_string(e_err));
  RecordProperty("duration_rel_error", std::to_string(t_err));
  std::printf("[impact] %s zeta=%.2f r=(%.3f,%.3f) omega0 dt %.5f: e=%.6f (exact %.6f, rel err %.2e), "
              "tc=%.8f (exact %.8f, rel err %+.3e)",
              c.scheme == Integrator::Gear ? "Gear  " : "Verlet", c.zeta, c.r1, c.r2, im.h, im.e, im.e_exact, e_err,
              im.tc, im.tc_exact, t_err);
  EXPECT_LT(e_err, 5e-3);
  if (c.scheme == Integrator::Gear) {
    const double bound = e_end + std::pow(im.h, 4);
    std::printf(", bound %.2e\n", bound);
    EXPECT_LE(std::abs(t_err), bound);
  } else {
    const double t_map = verlet_discrete_duration(im.w0, c.zeta, im.dt);
    const double map_err = t_map / im.tc_exact - 1;
    std::printf(", one-step matrix %+.3e (|measured - matrix| %.2e, bound %.2e)\n", map_err,
                std::abs(im.tc - t_map) / im.tc_exact, e_end);
    EXPECT_LE(std::abs(im.tc - t_map) / im.tc_exact, e_end);
    EXPECT_LE(std::abs(t_err), std::abs(map_err) + e_end);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, NormalImpact,
    ::testing::Values(ImpactCase{0.05, 0.5, 0.5, Integrator::Gear}, ImpactCase{0.3, 0.5, 0.5, Integrator::Gear},
                      ImpactCase{0.05, 0.375, 0.625, Integrator::Gear},
                      ImpactCase{0.3, 0.375, 0.625, Integrator::Gear},
                      ImpactCase{0.05, 0.5, 0.5, Integrator::Verlet},
                      ImpactCase{0.3, 0.5, 0.5, Integrator::Verlet},
                      ImpactCase{0.05, 0.375, 0.625, Integrator::Verlet},
                      ImpactCase{0.3, 0.375, 0.625, Integrator::Verlet}),
    [](const ::testing::TestParamInfo<ImpactCase>& info) {
      const ImpactCase& c = info.param;
      std::string name = c.scheme == Integrator::Gear ? "Gear" : "Verlet";
      name += c.zeta < 0.1 ? "_zeta005" : "_zeta030";
      name += c.r1 == c.r2 ? "_equal" : "_unequal";
      return name;
    });

// A head-on impact produces no tangential force: with friction (mu = 0.5) and rotation
// switched on, the tangential relative velocity is exactly zero at every step (centres on
// one horizontal line, velocities along it), so the spring, the torques and the spins
// must stay exactly 0 at every step, and the normal dynamics are those without friction
// to round-off. A tangential slip taken from the normal velocity, a spring not reset, a
// torque from the normal force or a spin term with the wrong pair order would all make
// one of them nonzero.
TEST(NormalImpactFrictional, HeadOnImpactCreatesNoSpin) {
  const Impact a = run_impact(0.3, 0.375, 0.625, Integrator::Gear, false);
  for (Integrator scheme : {Integrator::Gear, Integrator::Verlet}) {
    SCOPED_TRACE(scheme == Integrator::Gear ? "Gear" : "Verlet");
    const Impact b = run_impact(0.3, 0.375, 0.625, scheme, true);
    EXPECT_GT(b.contacts_seen, 100);
    EXPECT_EQ(b.max_ft, 0);
    EXPECT_EQ(b.max_torque, 0);
    EXPECT_EQ(b.max_spin, 0);
    if (scheme == Integrator::Gear) {
      EXPECT_NEAR(a.e, b.e, 1e-12);
      EXPECT_NEAR(a.tc, b.tc, 1e-12);
    }
  }
}

// The dashpot's force, -2 zeta sqrt(kn m_eff) v_n along the normal, follows a change of
// stiffness or density made between two force evaluations without a neighbour rebuild
// (the law's sqrt(kn m_eff) is kept per pair between evaluations).
TEST(NormalDashpot, FollowsStiffnessAndDensityWithoutRebuild) {
  const double r1 = 0.375, r2 = 0.625, overlap = 0.01, vn = 0.3, zeta = 0.2;
  std::vector<Disk> d(2);
  d[0] = {8.0, 10.0, r1, 0.5 * vn, 0, 0};
  d[1] = {8.0 + r1 + r2 - overlap, 10.0, r2, -0.5 * vn, 0, 0};  // approaching along +x
  Simulation sim = make_sim({20, 0, 0, 20}, d);
  sim.contact.zeta = real(zeta);
  sim.model = dem::ModelFlags::none().with_damping();
  sim.initialize();
  for (const auto [kn, rho] : {std::pair{1000.0, 1.0}, std::pair{4000.0, 1.0}, std::pair{4000.0, 2.5}}) {
    sim.contact.kn = real(kn);
    sim.p.material.rho = real(rho);
    compute_forces(sim.model, sim.contact, sim.p, sim.nl, sim.cell, sim.dt);
    const double m1 = disk_mass(r1, rho), m2 = disk_mass(r2, rho), meff = m1 * m2 / (m1 + m2);
    // Force on disk 1 (at +x): elastic push +kn delta, dashpot against the approach (+x too).
    const double expected = kn * overlap + 2 * zeta * std::sqrt(kn * meff) * vn;
    const PairState st = pair_state(sim.nl, sim.p, 0, 1);
    ASSERT_TRUE(st.found);
    EXPECT_NEAR(st.force_on_b.x, expected, 1e-9 * expected) << "kn " << kn << ", rho " << rho;
    EXPECT_NEAR(st.force_on_b.y, 0, 1e-12);
  }
}

// The per-pair sqrt(kn m_eff) follows the list: after a rebuild with other radii (same
// pair count, so nothing but the list's version says the cache is stale) the dashpot
// uses the new reduced mass.
TEST(NormalDashpot, FollowsTheRadiiThroughARebuild) {
  const double overlap = 0.01, vn = 0.3, zeta = 0.2, kn = 1000;
  std::vector<Disk> d(2);
  d[0] = {8.0, 10.0, 0.375, 0.5 * vn, 0, 0};
  d[1] = {9.0 - overlap, 10.0, 0.625, -0.5 * vn, 0, 0};
  Simulation sim = make_sim({20, 0, 0, 20}, d, kn);
  sim.contact.zeta = real(zeta);
  sim.model = dem::ModelFlags::none().with_damping();
  sim.initialize();
  for (const double r1 : {0.375, 0.5, 0.25}) {
    const double r2 = 1 - r1;  // the same contact, the mass split otherwise
    auto rh = Kokkos::create_mirror_view(sim.p.radius);
    Kokkos::deep_copy(rh, sim.p.radius);
    for (int i = 0; i < 2; ++i) rh(i) = real(host(sim.p.gid)[size_t(i)] == 0 ? r1 : r2);
    Kokkos::deep_copy(sim.p.radius, rh);
    const long version = sim.nl.version;
    build_neighbors(sim.nl, sim.p, sim.cell, false);
    EXPECT_NE(sim.nl.version, version);
    compute_forces(sim.model, sim.contact, sim.p, sim.nl, sim.cell, sim.dt);
    const double m1 = disk_mass(r1), m2 = disk_mass(r2), meff = m1 * m2 / (m1 + m2);
    const double expected = kn * overlap + 2 * zeta * std::sqrt(kn * meff) * vn;
    const PairState st = pair_state(sim.nl, sim.p, 0, 1);
    ASSERT_TRUE(st.found);
    EXPECT_NEAR(st.force_on_b.x, expected, 1e-9 * expected) << "r1 " << r1;
  }
}

}  // namespace

// The time step's restitution limit (dem::restitution_dt_fraction, which the app warns
// against): at it, a head-on impact of equal disks rebounds within 2 % of
// exp(-pi zeta / sqrt(1 - zeta^2)) at each of 16 phases of its start within a step; at
// the default dt_fraction 0.1 with zeta 0.1 it does not (measured through the app: up to
// 6.3 % with Gear, 6.0 % with Verlet, docs/accuracy.md).
TEST(NormalImpact, RestitutionWithinTwoPercentAtTheTimeStepLimit) {
  for (const Integrator scheme : {Integrator::Gear, Integrator::Verlet})
    for (const double zeta : {0.0, 0.05, 0.1, 0.3, 0.6}) {
      const double f = restitution_dt_fraction(scheme, zeta);
      double worst = 0;
      for (int k = 0; k < 16; ++k) {
        const Impact im = run_impact(zeta, 0.5, 0.5, scheme, false, f, k / 16.0);
        worst = std::max(worst, std::abs(im.e / im.e_exact - 1));
      }
      EXPECT_LE(worst, 0.02) << (scheme == Integrator::Gear ? "Gear" : "Verlet") << " zeta " << zeta << " dt_fraction " << f;
    }
  double worst = 0;
  for (int k = 0; k < 16; ++k) {
    const Impact im = run_impact(0.1, 0.5, 0.5, Integrator::Gear, false, 0.1, k / 16.0);
    worst = std::max(worst, std::abs(im.e / im.e_exact - 1));
  }
  EXPECT_GT(worst, 0.02) << "the default step is within the limit: the warning would be wrong";
}

