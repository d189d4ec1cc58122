// What timeseries.csv reports against the state the run wrote at the same moment
// (state/final, written right after the last row): z = 2 N_c / N, z without rattlers by
// the rule of SPEC.md applied by brute force (a particle with fewer than 2 contacts, with
// friction, is a rattler; removing it lowers its neighbours' counts; repeated until none
// is left), and the void ratio e = (A - A_s) / A_s with A = |det h| and A_s = sum pi r^2.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "app_run.hpp"

using apptest::TempDir;

namespace {

std::vector<std::vector<std::string>> csv_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::vector<std::string>> out;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || !(std::isdigit(line[0]) || std::isalpha(line[0]))) continue;
    std::vector<std::string> f;
    std::istringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) f.push_back(x);
    out.push_back(f);
  }
  return out;  // the header row first
}

// The 4 numbers of `key = [a, b, c, d]` in a meta.toml.
std::vector<double> meta_matrix(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + " = [", 0) == 0) {
      std::vector<double> v;
      std::string body = line.substr(line.find('[') + 1);
      for (char& c : body) if (c == ',' || c == ']') c = ' ';
      std::istringstream ls(body);
      double x;
      while (ls >> x) v.push_back(x);
      return v;
    }
  return {};
}

TEST(Outputs, CoordinationAndVoidRatioMatchTheFinalState) {
  TempDir d;
  const std::string f = d.write("s.toml", apptest::small_scene());
  int rc = -1;
  const std::string log = apptest::app_output(f + " -o " + (d.path / "out").string() + " --no-figures", &rc);
  ASSERT_EQ(rc, 0) << log;
  const auto ts = csv_rows((d.path / "out" / "timeseries.csv").string());
  ASSERT_GE(ts.size(), 2u);
  std::map<std::string, size_t> col;
  for (size_t k = 0; k < ts[0].size(); ++k) col[ts[0][k]] = k;
  const auto& last = ts.back();
  ASSERT_EQ(last[col["stage"]], "biaxial");

  const std::string st = (d.path / "out" / "state" / "final").string();
  const auto parts = csv_rows(st + "/particles.csv");
  const auto cons = csv_rows(st + "/contacts.csv");
  const int n = int(parts.size()) - 1;
  ASSERT_EQ(n, 64);
  std::vector<double> radius(static_cast<size_t>(n));
  for (size_t k = 1; k < parts.size(); ++k) radius[size_t(std::stoi(parts[k][0]))] = std::stod(parts[k][1]);
  std::vector<std::vector<int>> adj(static_cast<size_t>(n));
  for (size_t k = 1; k < cons.size(); ++k) {
    const int i = std::stoi(cons[k][0]), j = std::stoi(cons[k][1]);
    adj[size_t(i)].push_back(j);
    adj[size_t(j)].push_back(i);
  }
  const int nc = int(cons.size()) - 1;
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
  EXPECT_NEAR(std::stod(last[col["z"]]), z, 1e-5 * z);
  EXPECT_NEAR(std::stod(last[col["z_no_rattlers"]]), z_nr, 1e-5 * z_nr);
  EXPECT_EQ(std::stoi(last[col["n_contacts"]]), nc);

  const auto h = meta_matrix(st + "/meta.toml", "h");
  ASSERT_EQ(h.size(), 4u);
  double as = 0;
  for (double r : radius) as += M_PI * r * r;
  const double e = std::abs(h[0] * h[3] - h[1] * h[2]) / as - 1;
  EXPECT_NEAR(std::stod(last[col["e"]]), e, 1e-7 * e);
}

}  // namespace
