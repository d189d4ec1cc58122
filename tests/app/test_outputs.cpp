// What timeseries.csv reports against the state the run wrote at the same moment
// (state/final, written right after the last row): z = 2 N_c / N, z without rattlers by
// the rule of SPEC.md applied by brute force (a particle with fewer than 2 contacts, with
// friction, is a rattler; removing it lowers its neighbours' counts; repeated until none
// is left), and the void ratio e = (A - A_s) / A_s with A = |det h| and A_s = sum pi r^2.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "app_run.hpp"
#include "state_files.hpp"

using apptest::TempDir;

namespace {

TEST(Outputs, CoordinationAndVoidRatioMatchTheFinalState) {
  TempDir d;
  const std::string f = d.write("s.toml", apptest::small_scene());
  int rc = -1;
  const std::string log = apptest::app_output(f + " -o " + (d.path / "out").string() + " --no-figures", &rc);
  ASSERT_EQ(rc, 0) << log;
  const apptest::Timeseries ts = apptest::read_timeseries(d.path / "out" / "timeseries.csv");
  ASSERT_GE(ts.rows.size(), 1u);
  const auto& last = ts.rows.back();
  ASSERT_EQ(last.at(ts.col("stage")), "biaxial");

  // The state through the format's one reader (tested against the writer in test_checkpoint).
  const app::StateFiles st = app::read_state_files((d.path / "out" / "state" / "final").string());
  const int n = st.meta.n;
  ASSERT_EQ(n, 64);
  const size_t cg = st.particles.col("gid"), cr = st.particles.col("r");
  std::vector<double> radius(static_cast<size_t>(n));
  for (const auto& w : st.particles.rows) radius[size_t(w[cg])] = w[cr];
  std::vector<std::vector<int>> adj(static_cast<size_t>(n));
  const size_t ci = st.contacts.col("i"), cj = st.contacts.col("j");
  for (const auto& w : st.contacts.rows) {
    const int i = int(w[ci]), j = int(w[cj]);
    adj[size_t(i)].push_back(j);
    adj[size_t(j)].push_back(i);
  }
  const int nc = int(st.contacts.rows.size());
  ASSERT_GT(nc, n);

  // Rattlers peeled by brute force: sweep until no particle changes.
  std::vector<bool> kept(static_cast<size_t>(n), true);
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i) {
      if (!kept[size_t(i)]) continue;
      int deg = 0;
      for (int j : adj[size_t(i)]) deg += kept[size_t(j)];
      if (deg < 2) { kept[size_t(i)] = false; changed = true; }
    }
  }
  int nk = 0, links2 = 0;
  for (int i = 0; i < n; ++i)
    if (kept[size_t(i)]) {
      ++nk;
      for (int j : adj[size_t(i)]) links2 += kept[size_t(j)];
    }
  const double z = 2.0 * nc / n, z_nr = nk ? double(links2) / nk : 0;  // links2 counts each link twice
  EXPECT_LT(nk, n) << "no rattler: the check would not see the rule";
  EXPECT_NEAR(std::stod(last.at(ts.col("z"))), z, 1e-5 * z);
  EXPECT_NEAR(std::stod(last.at(ts.col("z_no_rattlers"))), z_nr, 1e-5 * z_nr);
  EXPECT_EQ(std::stoi(last.at(ts.col("n_contacts"))), nc);

  const auto& h = st.meta.h;
  double as = 0;
  for (double r : radius) as += M_PI * r * r;
  const double e = std::abs(h[0] * h[3] - h[1] * h[2]) / as - 1;
  EXPECT_NEAR(std::stod(last.at(ts.col("e"))), e, 1e-7 * e);
}

}  // namespace
