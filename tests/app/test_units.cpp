// Units: a run's dimensionless results depend only on the scene's dimensionless groups.
// The same scene at sigma0, <d> and rho scaled by powers of two must write the same
// timeseries.csv byte for byte: every dimensional quantity (lengths, masses, kn, F0, dt,
// rates, cell mass and damping) is then scaled by a power of two, which floating point
// does exactly (no rounding, barring overflow), so every operation of the run gives the
// scaled result of the unit-scale run; the file holds dimensionless values only
// (stresses / sigma0, time / t*, ke / (sigma0 <d>^2), strains, e, z, counts). A factor
// that is not a power of two (sigma0 = 3) rounds differently and may differ at round-off.
// And the loading rate follows the inertial number: d eps11 / d(t / t*) = I.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "app_run.hpp"

using apptest::TempDir;

namespace {

// Runs the scene, returns timeseries.csv.
std::string timeseries(const std::string& text) {
  TempDir d;
  const std::string f = d.write("s.toml", text);
  int rc = -1;
  const std::string log = apptest::app_output(f + " -o " + (d.path / "out").string() + " --no-figures --threads 1", &rc);
  EXPECT_EQ(rc, 0) << log;
  return apptest::read_file(d.path / "out" / "timeseries.csv");
}

// "" if the texts are equal, else the first line where they differ.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = bool(std::getline(ia, la)), gb = bool(std::getline(ib, lb));
    if (!ga && !gb) return "";
    if (ga != gb || la != lb) return "line " + std::to_string(line) + ": '" + la + "' against '" + lb + "'";
  }
}

struct Row { std::string stage; double time, eps11; };
std::vector<Row> rows(const std::string& csv) {
  const apptest::Timeseries t = apptest::parse_timeseries(csv);
  const size_t cs = t.col("stage"), ct = t.col("time"), ce = t.col("eps11");
  std::vector<Row> out;
  for (const auto& r : t.rows) out.push_back({r.at(cs), std::stod(r.at(ct)), std::stod(r.at(ce))});
  return out;
}

TEST(Units, PowersOfTwoGiveTheSameDimensionlessRun) {
  const std::string base = timeseries(apptest::small_scene("", "1"));
  ASSERT_GT(rows(base).size(), 10u);
  struct Case { const char* what; std::string units, sigma0; };
  const Case cases[] = {{"sigma0 = 4", "", "4"},
                        {"<d> = 2", "mean_diameter = 2\n", "1"},
                        {"rho = 4", "density = 4\n", "1"},
                        {"sigma0 = 1/4, <d> = 1/2, rho = 4", "mean_diameter = 0.5\ndensity = 4\n", "0.25"}};
  for (const Case& c : cases) EXPECT_EQ(first_difference(timeseries(apptest::small_scene(c.units, c.sigma0)), base), "") << c.what;
}

// Loading at constant engineering rate epsdot = I / t*: eps11 is linear in t / t* with
// slope I (the rows' time and strain are printed to 10 and 8 significant digits).
TEST(Units, AxialRateIsTheInertialNumberOverTheTimeUnit) {
  for (const char* sigma0 : {"1", "4", "3"}) {
    const auto r = rows(timeseries(apptest::small_scene("mean_diameter = 0.5\n", sigma0)));
    std::vector<Row> bx;
    for (const auto& x : r) if (x.stage == "biaxial") bx.push_back(x);
    ASSERT_GE(bx.size(), 5u) << sigma0;
    const Row &a = bx[1], &b = bx.back();
    EXPECT_NEAR((b.eps11 - a.eps11) / (b.time - a.time), 1e-3, 1e-3 * 1e-6) << "sigma0 = " << sigma0;
  }
}

}  // namespace

namespace {

// A scene that starts from a state ([sample] placement = "state") is in the state's
// units: a [units] density or mean diameter other than the state's is refused before
// anything is written (exit 2, file:line: key).
TEST(Units, FromStateInOtherUnitsRefused) {
  TempDir d;
  const std::string f = d.write("s.toml", apptest::small_scene());
  int rc = -1;
  apptest::app_output(f + " -o " + (d.path / "run").string() + " --no-figures", &rc);
  ASSERT_EQ(rc, 0);
  const std::string state = (d.path / "run" / "state" / "iso").string();
  const std::string start = "[sample]\nplacement = \"state\"\nstate = \"" + state + "\"\n";
  for (const std::string key : {"density = 2", "mean_diameter = 2"}) {
    const std::string g = d.write("from.toml", "[units]\n" + key + "\n" + start + apptest::loading_stage("0.002", "[]"));
    const std::string log = apptest::app_output(g + " -o " + (d.path / "out").string() + " --no-figures", &rc);
    EXPECT_EQ(rc, 2) << log;
    EXPECT_NE(log.find(g + ":2: [units] " + key.substr(0, key.find(' '))), std::string::npos) << log;
    EXPECT_FALSE(apptest::fs::exists(d.path / "out")) << key;
  }
  // In the state's units it loads and runs to the end of loading (damped and undamped),
  // its first stage starting from the state's contacts: the forces and the neighbour
  // list are rebuilt from the state, so its first row, one step on, has the contacts and
  // the lateral stress of the original run's first loading row, also one step from it.
  const auto before = apptest::read_timeseries(d.path / "run" / "timeseries.csv");
  const auto first = std::find_if(before.rows.begin(), before.rows.end(),
                                  [&](const auto& r) { return r.at(before.col("stage")) == "biaxial"; });
  ASSERT_NE(first, before.rows.end());
  const double c0 = std::stod(first->at(before.col("n_contacts"))), s0 = std::stod(first->at(before.col("s22")));
  for (const std::string zeta : {"zeta = 0.1", "zeta = 0"}) {
    std::string stage = apptest::loading_stage("0.002", "[]");
    stage.replace(stage.find("zeta = 0.1"), 10, zeta);
    const std::string g = d.write("same.toml", start + "[output]\ncheckpoint_minutes = 0\n" + stage);
    const auto out = d.path / ("same" + std::to_string(zeta.size()));
    const std::string log = apptest::app_output(g + " -o " + out.string() + " --no-figures", &rc);
    EXPECT_EQ(rc, 0) << log;
    const auto after = apptest::read_timeseries(out / "timeseries.csv");
    ASSERT_FALSE(after.rows.empty()) << zeta;
    const double c1 = std::stod(after.rows[0].at(after.col("n_contacts")));
    const double s1 = std::stod(after.rows[0].at(after.col("s22")));
    EXPECT_NEAR(c1, c0, 0.02 * c0) << zeta;
    EXPECT_NEAR(s1, s0, 0.02) << zeta;
  }
}

}  // namespace
