// Reductions of kernels/diagnostics.*: the rattler rule behind z_no_rattlers and the
// unbalanced-force equilibrium criterion, on constructed configurations whose answer is
// known, and against brute-force host implementations of the same rules.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

// Host reference for the rattler rule (SPEC: a particle with fewer than min_contacts
// contacts is a rattler, applied recursively): contacts from the geometry (brute force
// over images, delta = r_a + r_b - |l| >= 0), then passes that each remove every particle
// with fewer than min_contacts contacts among the particles still kept, until a pass
// removes nothing. Counts the rattlers, the contacts among the kept particles, z and
// z without rattlers.
struct RefCoordination {
  int contacts = 0, rattlers = 0, kept_links = 0, passes = 0;
  double z = 0, z_no_rattlers = 0;
  std::vector<char> removed;
};

std::vector<GidPair> touching_pairs(const Snapshot& sn, const Mat2& h) {
  std::vector<GidPair> out;
  const int n = int(sn.radius.size());
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int ix = -1; ix <= 1; ++ix)
        for (int iy = -1; iy <= 1; ++iy) {
          const Vec2 l = h * (sn.s[b] + vec(ix, iy) - sn.s[a]);
          if (sn.radius[a] + sn.radius[b] - norm(l) >= 0) out.push_back({a, b});
        }
  return out;
}

RefCoordination reference(const Snapshot& sn, const Mat2& h, int min_contacts) {
  const auto pairs = touching_pairs(sn, h);
  const int n = int(sn.radius.size());
  RefCoordination r;
  r.contacts = int(pairs.size());
  r.z = 2.0 * r.contacts / n;
  r.removed.assign(n, 0);
  for (bool changed = true; changed; ++r.passes) {
    changed = false;
    std::vector<int> deg(n, 0);
    for (const auto& [a, b] : pairs)
      if (!r.removed[a] && !r.removed[b]) { ++deg[a]; ++deg[b]; }
    std::vector<char> next = r.removed;
    for (int i = 0; i < n; ++i)
      if (!r.removed[i] && deg[i] < min_contacts) { next[i] = 1; changed = true; }
    r.removed = next;
  }
  for (char c : r.removed) r.rattlers += c;
  for (const auto& [a, b] : pairs) r.kept_links += !r.removed[a] && !r.removed[b];
  const int kept = n - r.rattlers;
  r.z_no_rattlers = kept > 0 ? 2.0 * r.kept_links / kept : 0;
  return r;
}

// A compressed hexagonal cluster (centre C and ring R0..R5 at spacing a = 0.98, overlap
// 0.02: C has 6 contacts, each ring disk 3: C and its two ring neighbours) with
// attachments that become rattlers only on a later pass:
//  - P in the outer pocket of R0 and R1 (touching both) and Q outside P touching P only:
//    P has 3 contacts, Q 1. Pass 1 removes Q (1 < 2 and 1 < 3); with min_contacts = 3,
//    P is down to 2 and goes on pass 2; with min_contacts = 2 it stays (R0, R1).
//  - S beyond R3 (touching R3 only) and T beyond S (touching S only): S has 2 contacts,
//    T 1. min_contacts = 2: pass 1 removes T, pass 2 S (down to 1). min_contacts = 3:
//    both go on pass 1.
//  - I, far from everything: no contact.
// Expected, min_contacts = 3: rattlers {Q, P, S, T, I} = 5, kept C + ring with
// 6 + 6 = 12 links, z' = 24/7, passes: 2 that remove (3 with the one that finds nothing);
// min_contacts = 2: rattlers {Q, T, S, I} = 4, kept C + ring + P with 12 + 2 links,
// z' = 28/8. A single pass (no recursion) keeps P (min 3) and S (min 2); a threshold of
// 1 keeps everything but I; both change the counts.
std::vector<Disk> hex_cluster_with_tails() {
  const double a = 0.98, cx = 10, cy = 10;
  std::vector<Disk> d;
  d.push_back({cx, cy, 0.5});  // 0: C
  for (int k = 0; k < 6; ++k) {  // 1..6: R0..R5
    const double phi = k * kPi / 3;
    d.push_back({cx + a * std::cos(phi), cy + a * std::sin(phi), 0.5});
  }
  const double c30 = std::cos(kPi / 6), s30 = std::sin(kPi / 6), rp = a * std::sqrt(3.0);
  d.push_back({cx + rp * c30, cy + rp * s30, 0.5});              // 7: P
  d.push_back({cx + (rp + a) * c30, cy + (rp + a) * s30, 0.5});  // 8: Q
  d.push_back({cx - 2 * a, cy, 0.5});                            // 9: S
  d.push_back({cx - 3 * a, cy, 0.5});                            // 10: T
  d.push_back({3, 3, 0.5});                                      // 11: I
  return d;
}

void expect_matches_reference(const Simulation& sim, int min_contacts, const char* what) {
  SCOPED_TRACE(std::string(what) + ", min_contacts " + std::to_string(min_contacts));
  const Snapshot sn = snapshot(sim.p, sim.cell.h);
  const RefCoordination ref = reference(sn, sim.cell.h, min_contacts);
  const Coordination got = coordination(sim.p, sim.nl, min_contacts);
  std::printf("[diagnostics] %s, min %d: contacts %d (ref %d), rattlers %d (ref %d, %d passes), z %.6f (ref %.6f), "
              "z' %.6f (ref %.6f)\n", what, min_contacts, got.contacts, ref.contacts, got.rattlers, ref.rattlers,
              ref.passes, double(got.z), ref.z, double(got.z_no_rattlers), ref.z_no_rattlers);
  EXPECT_EQ(got.contacts, ref.contacts);
  EXPECT_EQ(got.rattlers, ref.rattlers);
  EXPECT_NEAR(got.z, ref.z, 1e-12);
  EXPECT_NEAR(got.z_no_rattlers, ref.z_no_rattlers, 1e-12);
}

TEST(Rattlers, RecursiveRemovalOnConstructedCluster) {
  const Mat2 h{20, 0, 0, 20};
  Simulation sim = make_sim(h, hex_cluster_with_tails(), 1000, 0.2);
  sim.model = dem::ModelFlags::none();
  sim.initialize();
  ASSERT_EQ(sim.last.contacts, 6 + 6 + 2 + 1 + 1 + 1);  // spokes, ring, P-R0/R1, P-Q, R3-S, S-T
  for (int m : {2, 3}) expect_matches_reference(sim, m, "hex cluster");
  // The hand-derived answers (above), independent of the reference.
  const Coordination c3 = coordination(sim.p, sim.nl, 3);
  EXPECT_EQ(c3.rattlers, 5);
  EXPECT_NEAR(c3.z_no_rattlers, 24.0 / 7, 1e-12);
  EXPECT_NEAR(c3.z, 2.0 * 17 / 12, 1e-12);
  const Coordination c2 = coordination(sim.p, sim.nl, 2);
  EXPECT_EQ(c2.rattlers, 4);
  EXPECT_NEAR(c2.z_no_rattlers, 28.0 / 8, 1e-12);
  // The reference needs a second removing pass in both cases (the point of the setup).
  const Snapshot sn = snapshot(sim.p, h);
  EXPECT_EQ(reference(sn, h, 3).passes, 3);
  EXPECT_EQ(reference(sn, h, 2).passes, 3);
}

// Random overlapping disks at packing fraction 0.55 (degrees 0 to 6 or so, many chains
// and pockets, contacts across the periodic boundary), and the same after sorting the
// particles (local indices != gids): the kernel's rule equals the brute-force one.
TEST(Rattlers, RandomPackingMatchesBruteForce) {
  const Mat2 h{18, 4, 0, 16};
  std::vector<Disk> d = random_disks(300, h, 5.0 / 3.0, 2024);
  const double scale = std::sqrt(0.55 * h.det() / total_disk_area(d));
  for (auto& x : d) x.r *= scale;
  Simulation sim = make_sim(h, d, 1000, 0.2);
  sim.model = dem::ModelFlags::none();
  sim.sort_every = 1;
  sim.initialize();
  for (int m : {2, 3}) expect_matches_reference(sim, m, "random 300");
  const Snapshot sn = snapshot(sim.p, h);
  EXPECT_GE(reference(sn, h, 3).passes, 3);  // recursion matters here as well
}

// dem::unbalanced_force = (mean over particles of |F_i|) / (mean over contacts of the
// elastic normal force kn delta). Configuration (kn = 1000, no damping, at rest): B with
// A to its left at overlap d1 = 0.03 and C above at overlap d2 = 0.04 (A and C do not
// touch), and D near C but not touching (gap 0.05, inside the skin: a pair of the list
// that is not a contact). Forces: |F_A| = kn d1, |F_C| = kn d2, |F_B| = kn sqrt(d1^2 +
// d2^2) (the two pushes are perpendicular), F_D = 0. So
//   unbalanced = (d1 + d2 + sqrt(d1^2 + d2^2)) / 4 / ((d1 + d2) / 2) = 0.12 / 0.14 = 6/7.
// Counting the non-touching list pair as a contact would give 0.12/4 / (0.07/3) = 9/7;
// averaging over the contacts of the particles only (not D) 0.12/3 / 0.035 = 8/7; the
// cohesive force in the denominator changes it as well (second case).
TEST(UnbalancedForce, ExactOnConstructedConfiguration) {
  const double d1 = 0.03, d2 = 0.04, r = 0.5;
  std::vector<Disk> d(4);
  d[1] = {10, 10, r};                       // B
  d[0] = {10 - (2 * r - d1), 10, r};        // A
  d[2] = {10, 10 + (2 * r - d2), r};        // C
  d[3] = {10, 10 + (2 * r - d2) + 2 * r + 0.05, r};  // D
  Simulation sim = make_sim({20, 0, 0, 20}, d, 1000, 0.2);
  sim.model = dem::ModelFlags::none();
  sim.initialize();
  ASSERT_EQ(sim.last.contacts, 2);
  const PairState cd = pair_state(sim.nl, sim.p, 2, 3);
  ASSERT_TRUE(cd.found) << "C-D should be a list pair";
  EXPECT_EQ(cd.touching, 0);
  const double expected = (d1 + d2 + std::sqrt(d1 * d1 + d2 * d2)) / 4 / ((d1 + d2) / 2);
  const double got = unbalanced_force(sim.p, sim.nl, sim.cell, sim.contact);
  std::printf("[diagnostics] unbalanced force %.15f, exact %.15f\n", got, expected);
  EXPECT_NEAR(expected, 6.0 / 7.0, 1e-15);
  EXPECT_NEAR(got, expected, 1e-10);

  // Bonded, F0 = 10: each contact force is kn delta - F0 (20 and 30, A-B and B-C), the
  // criterion's denominator stays the elastic force kn delta (30, 40):
  //   |F_B| = sqrt(20^2 + 30^2), unbalanced = (20 + 30 + sqrt(1300)) / 4 / 35.
  sim.model = dem::ModelFlags::none().with_cohesion();
  sim.contact.f0 = 10;
  sim.initialize();
  ASSERT_EQ(sim.make_contacts_cohesive(), 2);
  sim.initialize();
  const double expected_coh = (20 + 30 + std::sqrt(1300.0)) / 4 / 35;
  const double got_coh = unbalanced_force(sim.p, sim.nl, sim.cell, sim.contact);
  std::printf("[diagnostics] bonded: unbalanced force %.15f, exact %.15f\n", got_coh, expected_coh);
  EXPECT_NEAR(got_coh, expected_coh, 1e-10);
}

}  // namespace
