// Tangential contact law and its history, driven by calling compute_forces directly on
// a hand-set state (no integration), so that the law is isolated:
//   f_t <- f_t - kt (v_t - wr) dt,  |f_t| <= mu kn delta   (Coulomb on the elastic part),
// with v_t the relative velocity of j's centre along t = perp(n), n from i to j, and
// wr = omega_i r_i + omega_j r_j. The scalar f_t is the force on j along t; it is
// invariant under i <-> j (n and t both flip, and so does the relative velocity).
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>

#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

constexpr double kTol = 1e-12;

struct PairSetup {
  Mat2 h{20, 0, 0, 20};
  Particles p;
  NeighborList nl;
  Cell cell;
  ContactParams c;
  Vec2 n, t;        // contact normal from gid 0 to gid 1, and tangent
  double delta = 0; // overlap
};

// gid 0 at x0, gid 1 at x0 + (r0 + r1 - delta) n(angle); real velocity of gid 1
// relative to gid 0 = vt along t.
PairSetup pressed_pair(double angle, double delta, double vt, Vec2 x0 = vec(10, 10), double r0 = 0.5,
                       double r1 = 0.4, bool swap = false) {
  PairSetup ps;
  ps.n = vec(std::cos(angle), std::sin(angle));
  ps.t = perp(ps.n);
  ps.delta = delta;
  const double dist = r0 + r1 - delta;
  std::vector<Disk> d(2);
  d[0] = {x0.x, x0.y, r0, 0, 0, 0};
  d[1] = {x0.x + dist * ps.n.x, x0.y + dist * ps.n.y, r1, vt * ps.t.x, vt * ps.t.y, 0};
  if (swap) std::swap(d[0], d[1]);
  ps.p = make_particles(ps.h, d);
  if (swap) {  // keep gid 0 = the first disk above, whatever its array slot
    auto gid = Kokkos::create_mirror_view(ps.p.gid);
    gid(0) = 1; gid(1) = 0;
    Kokkos::deep_copy(ps.p.gid, gid);
  }
  ps.cell.h = ps.h;
  ps.nl.skin = 0.3;
  ps.c.kn = 1000; ps.c.kt = 800; ps.c.mu = 0.4; ps.c.f0 = 0; ps.c.zeta = 0;
  build_neighbors(ps.nl, ps.p, ps.cell, false);
  return ps;
}

// Stick, slide, elastic unloading on reversal and sliding the other way, with fixed
// positions and an imposed tangential velocity: exact arithmetic sequence of f_t.
TEST(Tangential, StickThenSlideThenReverse) {
  const double delta = 0.01, w = 0.1, dt = 1e-3;
  PairSetup ps = pressed_pair(0.3, delta, w);
  const ModelFlags fl{true, false, false, false};
  const double limit = ps.c.mu * ps.c.kn * delta;
  const double inc = ps.c.kt * w * dt;  // |df_t| per call
  double ft_expected = 0;
  int stick_calls = 0, slide_calls = 0;
  for (int k = 1; k <= 200; ++k) {
    if (k == 101) {  // reverse the tangential velocity
      auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p.v);
      v(1, 0) = -v(1, 0); v(1, 1) = -v(1, 1);
      Kokkos::deep_copy(ps.p.v, v);
    }
    const double dir = k <= 100 ? 1.0 : -1.0;
    ft_expected = std::max(-limit, std::min(limit, ft_expected - dir * inc));
    if (std::abs(ft_expected) < limit) ++stick_calls; else ++slide_calls;
    const ForceResult res = compute_forces(fl, ps.c, ps.p, ps.nl, ps.cell, dt);
    ASSERT_EQ(res.contacts, 1);
    const PairState st = pair_state(ps.nl, ps.p, 0, 1);
    ASSERT_TRUE(st.found);
    ASSERT_NEAR(st.ft, ft_expected, kTol * limit) << "call " << k;
    // Force on gid 1 = kn delta n + f_t t, on gid 0 the opposite.
    const Snapshot sn = snapshot(ps.p, ps.h);
    const Vec2 f1 = real(ps.c.kn * delta) * ps.n + real(ft_expected) * ps.t;
    ASSERT_NEAR(sn.f[1].x, f1.x, kTol * limit * 10);
    ASSERT_NEAR(sn.f[1].y, f1.y, kTol * limit * 10);
    ASSERT_NEAR(sn.f[0].x, -f1.x, kTol * limit * 10);
    ASSERT_NEAR(sn.f[0].y, -f1.y, kTol * limit * 10);
  }
  // The sequence did go through stick (kt u < mu kn delta) and slide in both senses.
  EXPECT_GT(stick_calls, 50);
  EXPECT_GT(slide_calls, 50);
  EXPECT_NEAR(ft_expected, limit, kTol * limit);
}

// With positions moved by the imposed velocity (the contact turns slightly), the
// spring still equals -kt times the accumulated tangential displacement while it
// sticks, and mu f_el once it slides.
TEST(Tangential, MovingPairStickAndSlide) {
  const double delta = 0.01, w = 0.05, dt = 1e-3;
  PairSetup ps = pressed_pair(-1.1, delta, w);
  const ModelFlags fl{true, false, false, false};
  double u = 0;  // accumulated tangential displacement: sum of v_t dt along the current t
  for (int k = 1; k <= 200; ++k) {
    const Snapshot sn = snapshot(ps.p, ps.h);
    const Vec2 l = branch(ps.h, sn.s[0], sn.s[1]);
    const double dist = norm(l);
    const Vec2 n = (real(1) / real(dist)) * l, t = perp(n);
    const double fel = ps.c.kn * (0.9 - dist);
    u += dot(ps.h * (sn.v[1] - sn.v[0]), t) * dt;
    const ForceResult res = compute_forces(fl, ps.c, ps.p, ps.nl, ps.cell, dt);
    ASSERT_EQ(res.contacts, 1);
    const PairState st = pair_state(ps.nl, ps.p, 0, 1);
    const double stick = -ps.c.kt * u, limit = ps.c.mu * fel;
    if (std::abs(stick) < limit) {
      ASSERT_NEAR(st.ft, stick, 1e-10) << "stick, call " << k;
    } else {
      ASSERT_NEAR(st.ft, -limit, 1e-10) << "slide, call " << k;
      u = -st.ft / ps.c.kt;  // the spring slipped: its elastic displacement is at the limit
    }
    drift_positions(ps.p, dt);
  }
}

// The Coulomb limit acts on the elastic part only: a cohesive contact (f_n = f_el - f0)
// with damping on still slides at mu kn delta, and its normal force is f_el - f0.
TEST(Tangential, CoulombLimitOnElasticPartOfCohesiveContact) {
  const double delta = 0.004, w = 0.2, dt = 1e-3;
  PairSetup ps = pressed_pair(2.0, delta, w);
  ps.c.f0 = 3;  // f_n = kn delta - f0 = 4 - 3: the limit must use 4, not 1
  ps.c.zeta = 0.2;
  {
    auto coh = Kokkos::create_mirror_view(ps.nl.cohesive);
    coh(0) = 1;
    Kokkos::deep_copy(ps.nl.cohesive, coh);
  }
  const ModelFlags fl{true, true, true, true};
  ForceResult res;
  for (int k = 0; k < 100; ++k) res = compute_forces(fl, ps.c, ps.p, ps.nl, ps.cell, dt);
  EXPECT_EQ(res.cohesive, 1);
  const double fel = ps.c.kn * delta;
  const PairState st = pair_state(ps.nl, ps.p, 0, 1);
  EXPECT_NEAR(st.ft, -ps.c.mu * fel, kTol * fel);
  // Zero normal relative velocity: no damping term.
  const Vec2 f1 = real(fel - ps.c.f0) * ps.n + real(-ps.c.mu * fel) * ps.t;
  EXPECT_NEAR(st.force_on_b.x, f1.x, kTol * fel);
  EXPECT_NEAR(st.force_on_b.y, f1.y, kTol * fel);
}

// Rotation: a spinning disk against a fixed one is loaded by kt omega r dt per call and
// both disks receive torque -r f_t; counter-rotating "gears" (omega_i r_i = -omega_j r_j)
// roll without slip and build no tangential force.
TEST(Tangential, SpinLoadsSpringAndTorques) {
  const double delta = 0.01, dt = 1e-3, om = 0.5;
  PairSetup ps = pressed_pair(0.7, delta, 0);
  const double r0 = 0.5, r1 = 0.4;
  {
    auto w = Kokkos::create_mirror_view(ps.p.omega);
    w(0) = 0; w(1) = om;
    Kokkos::deep_copy(ps.p.omega, w);
  }
  const ModelFlags fl{true, false, true, false};
  for (int k = 1; k <= 20; ++k) {
    compute_forces(fl, ps.c, ps.p, ps.nl, ps.cell, dt);
    const double ft = ps.c.kt * om * r1 * dt * k;  // j's contact point slips along -t
    const PairState st = pair_state(ps.nl, ps.p, 0, 1);
    ASSERT_NEAR(st.ft, ft, kTol * 10);
    const Snapshot sn = snapshot(ps.p, ps.h);
    ASSERT_NEAR(sn.torque[1], -r1 * ft, kTol * 10);  // opposes the spin
    ASSERT_NEAR(sn.torque[0], -r0 * ft, kTol * 10);
  }
  // Rolling without slip.
  PairSetup gears = pressed_pair(0.7, delta, 0);
  {
    auto w = Kokkos::create_mirror_view(gears.p.omega);
    w(0) = 0.5; w(1) = -0.5 * r0 / r1;
    Kokkos::deep_copy(gears.p.omega, w);
  }
  for (int k = 0; k < 20; ++k) compute_forces(fl, gears.c, gears.p, gears.nl, gears.cell, dt);
  EXPECT_NEAR(pair_state(gears.nl, gears.p, 0, 1).ft, 0.0, kTol);
  const Snapshot sg = snapshot(gears.p, gears.h);
  EXPECT_NEAR(sg.torque[0], 0.0, kTol);
  EXPECT_NEAR(sg.torque[1], 0.0, kTol);
}

// The same physical pair stored as (gid0, gid1) and as (gid1, gid0): identical forces
// and torques on each particle and the same tangential scalar, with translation,
// rotation and a moving contact direction.
TEST(Tangential, SpringInvariantUnderPairOrder) {
  const double delta = 0.012, dt = 1e-3;
  PairSetup a = pressed_pair(2.5, delta, 0.07, vec(10, 10), 0.5, 0.4, false);
  PairSetup b = pressed_pair(2.5, delta, 0.07, vec(10, 10), 0.5, 0.4, true);
  for (PairSetup* ps : {&a, &b}) {
    auto w = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps->p.omega);
    auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps->p.gid);
    for (int i = 0; i < 2; ++i) w(i) = gid(i) == 0 ? 0.3 : -0.1;
    Kokkos::deep_copy(ps->p.omega, w);
  }
  const ModelFlags fl{true, false, true, false};
  for (int k = 0; k < 150; ++k) {
    compute_forces(fl, a.c, a.p, a.nl, a.cell, dt);
    compute_forces(fl, b.c, b.p, b.nl, b.cell, dt);
    const Snapshot sa = snapshot(a.p, a.h), sb = snapshot(b.p, b.h);
    for (int g = 0; g < 2; ++g) {
      ASSERT_NEAR(sa.f[g].x, sb.f[g].x, kTol) << "call " << k;
      ASSERT_NEAR(sa.f[g].y, sb.f[g].y, kTol) << "call " << k;
      ASSERT_NEAR(sa.torque[g], sb.torque[g], kTol) << "call " << k;
    }
    auto fta = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), a.nl.ft);
    auto ftb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.ft);
    ASSERT_NEAR(fta(0), ftb(0), kTol);
    drift_positions(a.p, dt);
    drift_positions(b.p, dt);
  }
  // The spring was actually loaded (and slid part of the time).
  EXPECT_GT(std::abs(pair_state(a.nl, a.p, 0, 1).ft), 1.0);
}

// History through neighbour rebuilds: a run that rebuilds with sort=true (which
// reverses the pair's storage order) and a run whose pair crosses the periodic
// boundary (and is rebuilt and re-sorted on the way) both reproduce, per gid, the
// forces of an undisturbed reference run of the same relative motion.
class TangentialHistory : public ::testing::Test {
 protected:
  static constexpr double dt = 1e-3;
  static constexpr int calls = 300;
  // Relative motion: gid 1 moves along t at w; both also drift by 'drift' (real).
  std::vector<std::vector<Vec2>> run(Vec2 x0, Vec2 drift, int rebuild_every, bool* reordered,
                                     bool* crossed, std::vector<double>* ft_hist) {
    const double angle = -1.75, delta = 0.01, w = 0.06;
    PairSetup ps = pressed_pair(angle, delta, w, x0);
    {
      auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p.v);
      const Vec2 dv = ps.h.inverse() * drift;
      for (int i = 0; i < 2; ++i) { v(i, 0) += dv.x; v(i, 1) += dv.y; }
      Kokkos::deep_copy(ps.p.v, v);
      auto om = Kokkos::create_mirror_view(ps.p.omega);
      om(0) = 0.05; om(1) = 0.02;
      Kokkos::deep_copy(ps.p.omega, om);
    }
    const ModelFlags fl{true, false, true, false};
    std::vector<std::vector<Vec2>> forces;
    if (reordered) *reordered = false;
    if (crossed) *crossed = false;
    const Snapshot s0 = snapshot(ps.p, ps.h);
    for (int k = 0; k < calls; ++k) {
      if (rebuild_every > 0 && k > 0 && k % rebuild_every == 0) {
        build_neighbors(ps.nl, ps.p, ps.cell, true);
        auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ps.p.gid);
        if (reordered && gid(0) == 1) *reordered = true;
      }
      compute_forces(fl, ps.c, ps.p, ps.nl, ps.cell, dt);
      const Snapshot sn = snapshot(ps.p, ps.h);
      forces.push_back({sn.f[0], sn.f[1], vec(sn.torque[0], sn.torque[1])});
      if (ft_hist) ft_hist->push_back(pair_state(ps.nl, ps.p, 0, 1).ft);
      if (crossed)
        for (int g = 0; g < 2; ++g)
          for (int d = 0; d < 2; ++d) {
            const double a = d == 0 ? s0.s[g].x : s0.s[g].y, b = d == 0 ? sn.unwrapped[g].x : sn.unwrapped[g].y;
            if (std::floor(a) != std::floor(b)) *crossed = true;
          }
      drift_positions(ps.p, dt);
    }
    return forces;
  }
  static void expect_same(const std::vector<std::vector<Vec2>>& a, const std::vector<std::vector<Vec2>>& b,
                          double tol) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k)
      for (int q = 0; q < 3; ++q) {
        ASSERT_NEAR(a[k][q].x, b[k][q].x, tol) << "call " << k << " entry " << q;
        ASSERT_NEAR(a[k][q].y, b[k][q].y, tol) << "call " << k << " entry " << q;
      }
  }
};

TEST_F(TangentialHistory, SurvivesSortedRebuild) {
  // n points down from gid 0, so gid 1 lies in a lower bin: sorting puts it first.
  std::vector<double> ft_ref;
  const auto ref = run(vec(10, 10), vec(0, 0), 0, nullptr, nullptr, &ft_ref);
  bool reordered = false;
  const auto got = run(vec(10, 10), vec(0, 0), 7, &reordered, nullptr, nullptr);
  EXPECT_TRUE(reordered) << "the sort did not reverse the pair's order; the test lost its point";
  expect_same(ref, got, kTol);
  // The spring went through stick and slide in the run (|f_t| reached about mu kn delta).
  double ftmax = 0;
  for (double f : ft_ref) ftmax = std::max(ftmax, std::abs(f));
  EXPECT_GT(ftmax, 0.95 * 0.4 * 1000 * 0.01);
}

struct Crossing {
  const char* name;
  double x0, y0, vx, vy;
};

void PrintTo(const Crossing& c, std::ostream* os) { *os << c.name; }

class TangentialCrossing : public TangentialHistory, public ::testing::WithParamInterface<Crossing> {};

TEST_P(TangentialCrossing, SurvivesPeriodicBoundaryCrossing) {
  const Crossing c = GetParam();
  // Reference: same relative motion in the middle of the cell, never rebuilt.
  const auto ref = run(vec(10, 10), vec(c.vx, c.vy), 0, nullptr, nullptr, nullptr);
  // The pair drifts across a boundary; rebuilt (sorted) every 5 calls, so the list
  // sees it straddling the boundary, on both sides, and stored in both orders.
  bool reordered = false, crossed = false;
  const auto got = run(vec(c.x0, c.y0), vec(c.vx, c.vy), 5, &reordered, &crossed, nullptr);
  EXPECT_TRUE(crossed);
  EXPECT_TRUE(reordered);
  // Positions differ by a translation: round-off in s (|s| ~ 1, h = 20) only.
  expect_same(ref, got, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Cases, TangentialCrossing,
                         ::testing::Values(Crossing{"AcrossX", 19.6, 10.0, 2.0, 0.5},
                                           Crossing{"AcrossY", 10.7, 0.3, 0.0, -2.0}),
                         [](const ::testing::TestParamInfo<Crossing>& info) { return std::string(info.param.name); });

}  // namespace
