// Pairs across rank boundaries: the union over the ranks of the pairs each counts is the
// brute-force list (every pair within the cutoff exactly once), and every owned
// particle's pairs are all on its rank, for square, elongated and sheared cells and each
// grid of the run's ranks.
#include <gtest/gtest.h>

#include <set>

#include "distribute.hpp"
#include "halo.hpp"
#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

Comm world() { return Comm(MPI_COMM_WORLD); }

// Pairs as (gid_lo, gid_hi, counted here), of this rank's list.
std::vector<double> local_pairs(const Simulation& sim) {
  auto pi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.pair_i);
  auto pj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.pair_j);
  auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.gid);
  auto cnt = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.nl.counted);
  std::vector<double> out;
  for (int k = 0; k < sim.nl.n_pairs; ++k) {
    const int a = gid(pi(k)), b = gid(pj(k));
    out.insert(out.end(), {double(std::min(a, b)), double(std::max(a, b)), sim.halo ? double(cnt(k)) : 1.0});
  }
  return out;
}

void check_pairs(const Mat2& h, int n, int px, int py, const char* what) {
  const Comm comm = world();
  const double skin = 0.15;
  Simulation sim = make_sim(h, random_disks(n, h, 2.0, 99), 1000, skin);
  // A grid whose regions are thinner than the cutoff is refused (choose_grid never picks one).
  const Vec2 w = reduced_widths(sim.cell, 2 * max_radius(sim.p) + real(skin));
  if ((px > 1 && w.x * px > 1) || (py > 1 && w.y * py > 1)) return;
  const std::set<GidPair> expected = brute_force_pairs(snapshot(sim.p, h), h, skin);
  distribute(sim, comm, px, py);
  sim.model = ModelFlags::none();
  sim.initialize();
  // Owned particles over all ranks: each gid once.
  auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.p.gid);
  const std::vector<double> owned = comm.gather(std::vector<double>(gid.data(), gid.data() + sim.p.n));
  const std::vector<double> all = comm.gather(local_pairs(sim));
  if (comm.rank() != 0) return;
  std::set<int> ids(owned.begin(), owned.end());
  EXPECT_EQ(int(owned.size()), n) << what;
  EXPECT_EQ(int(ids.size()), n) << what;
  std::set<GidPair> counted, seen;
  int twice = 0;
  for (size_t k = 0; k < all.size(); k += 3) {
    const GidPair pr{int(all[k]), int(all[k + 1])};
    seen.insert(pr);
    if (all[k + 2] != 0 && !counted.insert(pr).second) ++twice;
  }
  EXPECT_EQ(twice, 0) << what << ": pairs counted by two ranks";
  EXPECT_EQ(counted, expected) << what << " (" << px << " x " << py << "): " << counted.size() << " counted, "
                               << expected.size() << " by brute force";
  EXPECT_EQ(seen, expected) << what;
}

// Every grid of this run's ranks (and the chosen one).
std::vector<std::pair<int, int>> grids(int P) {
  std::vector<std::pair<int, int>> g{{0, 0}};
  for (int px = 1; px <= P; ++px)
    if (P % px == 0) g.push_back({px, P / px});
  return g;
}

}  // namespace

TEST(MpiPairs, SquareCell) {
  for (auto [px, py] : grids(world().size())) check_pairs({16, 0, 0, 16}, 220, px, py, "square");
}

TEST(MpiPairs, ElongatedCell) {
  for (auto [px, py] : grids(world().size())) check_pairs({40, 0, 0, 8}, 280, px, py, "elongated");
}

TEST(MpiPairs, ShearedCell) {
  for (auto [px, py] : grids(world().size())) check_pairs({16, 7, 0, 15}, 220, px, py, "sheared");
}

TEST(MpiDecomposition, ChoosesTheGridWithTheLeastHalo) {
  Cell c;
  c.h = {16, 0, 0, 16};
  // 16 ranks on a square: 4 x 4 has half the halo of strips (16 wx + 16 wy against 32 wy).
  EXPECT_EQ(choose_grid(16, c, 1, 0).px, 4);
  // 4: 2 x 2 and 1 x 4 strips have the same halo (2 wx + 2 wy = 4 wy); the tie goes to strips.
  EXPECT_EQ(choose_grid(4, c, 1, 0).px, 1);
  c.h = {64, 0, 0, 16};  // long in x: cut across x
  EXPECT_EQ(choose_grid(4, c, 1, 0).px, 4);
  c.h = {16, 0, 0, 64};
  EXPECT_EQ(choose_grid(4, c, 1, 0).py, 4);
  c.h = {6, 0, 0, 64};   // 4 columns of width 1.5 would be thinner than the cutoff 2
  EXPECT_EQ(choose_grid(4, c, 2, 0).px, 1);
  EXPECT_EQ(choose_grid(64, c, 2, 0).px, 2);  // 2 x 32: rows exactly one cutoff wide
  EXPECT_THROW(choose_grid(128, c, 2, 0), std::runtime_error);
}
