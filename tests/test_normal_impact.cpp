// Normal impact of two disks with the linear spring-dashpot law.
//
// While in contact the relative normal coordinate delta obeys
//   m_eff delta'' = -kn delta - gamma delta',  gamma = 2 zeta sqrt(kn m_eff),
// (the normal force is not clipped at zero, so this holds until delta returns to 0).
// From delta(0) = 0, delta'(0) = v0 the contact lasts half a damped period and the
// separation speed is v0 times the decay over that half period:
//   t_c = pi / (omega0 sqrt(1 - zeta^2)),  e = exp(-zeta pi / sqrt(1 - zeta^2)),
//   omega0 = sqrt(kn / m_eff).
// The integrators are checked against both to 0.5 % with dt = contact_time / 200.
// Error budget: the damping force -gamma v_n jumps from 0 to gamma v0 when the contact
// closes (and back when it opens), at a time a fixed step does not resolve, so the
// impulse is off by O(gamma v0 dt) relative to m_eff v0: a relative error of order
// zeta omega0 dt <= 0.3 pi / 200 = 4.7e-3 (omega0 dt <= pi/200 for this dt).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

struct Impact {
  double e = 0, tc = 0;              // measured
  double e_exact = 0, tc_exact = 0;  // analytic
  int contacts_seen = 0;
};

Impact run_impact(double zeta, double r1, double r2, Integrator scheme, bool friction_rotation = false) {
  const double L = 20, gap = 0.05, v0 = 1.0;  // approach speed v0
  std::vector<Disk> d(2);
  d[0] = {8.0, 10.0, r1, 0.5 * v0, 0, 0};
  d[1] = {8.0 + r1 + r2 + gap, 10.0, r2, -0.5 * v0, 0, 0};
  Simulation sim = make_sim({real(L), 0, 0, real(L)}, d);
  sim.contact.zeta = real(zeta);
  sim.contact.mu = 0.5;
  sim.model = {friction_rotation, false, friction_rotation, true};
  sim.scheme = scheme;
  sim.initialize();
  sim.dt = sim.contact_time() / 200;

  const double m1 = disk_mass(r1), m2 = disk_mass(r2), meff = m1 * m2 / (m1 + m2);
  const double w0 = std::sqrt(sim.contact.kn / meff);
  Impact out;
  out.tc_exact = kPi / (w0 * std::sqrt(1 - zeta * zeta));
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
  const double e_err = std::abs(im.e / im.e_exact - 1), t_err = std::abs(im.tc / im.tc_exact - 1);
  RecordProperty("restitution_rel_error", std::to_string(e_err));
  RecordProperty("duration_rel_error", std::to_string(t_err));
  std::printf("[impact] %s zeta=%.2f r=(%.3f,%.3f): e=%.6f (exact %.6f, rel err %.2e), "
              "tc=%.6f (exact %.6f, rel err %.2e)\n",
              c.scheme == Integrator::Gear ? "Gear  " : "Verlet", c.zeta, c.r1, c.r2, im.e, im.e_exact, e_err,
              im.tc, im.tc_exact, t_err);
  EXPECT_LT(e_err, 5e-3);
  EXPECT_LT(t_err, 5e-3);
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

// A head-on impact produces no tangential force: with friction and rotation switched
// on the result is the same and no spin is created.
TEST(NormalImpactFrictional, HeadOnImpactCreatesNoSpin) {
  const Impact a = run_impact(0.3, 0.375, 0.625, Integrator::Gear, false);
  const Impact b = run_impact(0.3, 0.375, 0.625, Integrator::Gear, true);
  EXPECT_NEAR(a.e, b.e, 1e-12);
  EXPECT_NEAR(a.tc, b.tc, 1e-12);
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
  sim.model = {false, false, false, true};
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

}  // namespace
