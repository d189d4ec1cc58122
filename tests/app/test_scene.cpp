// Bad scene input: every error names the file, the line and the key; the app exits
// non-zero and writes nothing.
#include <gtest/gtest.h>

#include <string>

#include "app_run.hpp"
#include "scene.hpp"

namespace fs = std::filesystem;
using apptest::TempDir;

namespace {

// Loads `text` as a scene and returns the error message ("" if it loaded).
std::string error_of(const std::string& text, std::string* file = nullptr) {
  TempDir d;
  const std::string f = d.write("s.toml", text);
  if (file) *file = f;
  try {
    app::load_scene(f);
  } catch (const app::SceneError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& text, int line, const std::string& key, const std::string& why) {
  std::string file;
  const std::string msg = error_of(text, &file);
  ASSERT_FALSE(msg.empty()) << "accepted:\n" << text;
  EXPECT_NE(msg.find(file + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find(key), std::string::npos) << msg;
  EXPECT_NE(msg.find(why), std::string::npos) << msg;
}

}  // namespace

TEST(Scene, DefaultsAndValuesLoad) {
  TempDir d;
  const auto f = d.write("ok.toml", "[sample]\nn = 400\nr_ratio = 2\n[biaxial]\ninertial_number = 1e-3\nsnapshots = [0.01, 0.02]\n");
  const app::Scene s = app::load_scene(f);
  EXPECT_EQ(s.n, 400);
  EXPECT_DOUBLE_EQ(s.r_ratio, 2.0);
  EXPECT_DOUBLE_EQ(s.inertial_number, 1e-3);
  ASSERT_EQ(s.snapshots.size(), 2u);
  EXPECT_DOUBLE_EQ(s.kappa, 1000.0);  // default
}

TEST(Scene, UnknownKey) { expect_error("[sample]\nn = 400\nradius = 3\n", 3, "[sample] radius", "unknown key"); }
TEST(Scene, UnknownSection) { expect_error("\n[walls]\nk = 1\n", 2, "walls", "unknown"); }
TEST(Scene, WrongType) { expect_error("[contact]\nkappa = \"stiff\"\n", 2, "[contact] kappa", "expected a number"); }
TEST(Scene, IntegerExpected) { expect_error("[sample]\nn = 2.5\n", 2, "[sample] n", "expected an integer"); }
TEST(Scene, NegativeStiffness) { expect_error("[contact]\n\nkappa = -5\n", 3, "[contact] kappa", "must be in"); }
TEST(Scene, RadiusRatioBelowOne) { expect_error("[sample]\nr_ratio = 0.5\n", 2, "[sample] r_ratio", "must be in"); }
TEST(Scene, InertialNumberNotPositive) {
  expect_error("[biaxial]\ninertial_number = 0\n", 2, "[biaxial] inertial_number", "must be in (0");
  expect_error("[biaxial]\ninertial_number = -1e-4\n", 2, "[biaxial] inertial_number", "must be in (0");
}
TEST(Scene, BadChoice) { expect_error("[numerics]\nintegrator = \"euler\"\n", 2, "[numerics] integrator", "must be one of"); }
TEST(Scene, BadArrayEntry) { expect_error("[biaxial]\nsnapshots = [0.01, \"x\"]\n", 2, "[biaxial] snapshots", "expected numbers"); }
TEST(Scene, SyntaxError) { expect_error("[sample]\nn = = 3\n", 2, "syntax error", ""); }

TEST(Scene, MissingFile) {
  try {
    app::load_scene("/nonexistent/scene.toml");
    FAIL() << "accepted a missing file";
  } catch (const app::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.toml"), std::string::npos);
  }
}

// The executable: exit status and nothing written.
#ifdef DEM_BIAXIAL_EXE
using apptest::app_output;
using apptest::run_app;

TEST(App, BadSceneWritesNothing) {
  TempDir d;
  const auto f = d.write("bad.toml", "[contact]\nkappa = -1\n");
  const auto out = d.path / "out";
  EXPECT_EQ(run_app(f + " -o " + out.string()), 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST(App, MissingSceneFails) {
  TempDir d;
  const auto out = d.path / "out";
  EXPECT_NE(run_app((d.path / "none.toml").string() + " -o " + out.string()), 0);
  EXPECT_FALSE(fs::exists(out));
}

TEST(App, TooSmallCellRefused) {
  TempDir d;
  const auto f = d.write("small.toml", "[sample]\nn = 4\n");
  const auto out = d.path / "out";
  EXPECT_NE(run_app(f + " -o " + out.string()), 0);
  EXPECT_FALSE(fs::exists(out));
}

TEST(App, UnwritableOutputFails) {
  TempDir d;
  const auto f = d.write("ok.toml", "[sample]\nn = 100\n[shake]\ntime = 0.1\n");
  const auto blocker = d.write("file", "x");  // a regular file cannot hold an output folder
  EXPECT_NE(run_app(f + " -o " + blocker + "/out"), 0);
  EXPECT_TRUE(fs::is_regular_file(blocker));
}

// dt at the contact period itself: far beyond the stability limit of either scheme
// (binary contact: Verlet 2/pi = 0.64 tc, Gear sqrt(2)/pi = 0.45 tc; lower with damping
// and in dense packings, see docs/stability.md). The app must stop with a message that
// names the cause and the step, after writing state/blowup, and write no summary.
namespace {
void expect_blowup_stop(const std::string& integrator) {
  TempDir d;
  const auto f = d.write("unstable.toml", "[sample]\nn = 400\n[numerics]\nintegrator = \"" + integrator +
                                              "\"\ndt_fraction = 1.0\ncheck_stability = false\n");
  const auto out = d.path / "out";
  int rc = 0;
  const std::string text = app_output(f + " -o " + out.string() + " --no-figures", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(text.find("numerical instability"), std::string::npos) << text;
  EXPECT_NE(text.find("at step"), std::string::npos) << text;
  // The cause: a non-finite stress or cell, an overlap beyond a radius, or the
  // kernels' own refusal (non-finite positions or cell).
  EXPECT_TRUE(text.find("overlap of") != std::string::npos || text.find("non-finite") != std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out / "state" / "blowup" / "particles.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}
}  // namespace

TEST(App, UnstableTimeStepStopsWithSnapshot) { expect_blowup_stop("gear"); }
TEST(App, UnstableTimeStepStopsWithSnapshotVerlet) { expect_blowup_stop("verlet"); }

// The same time step with the default check: refused before anything is written (exit
// 2, file:line, the key, the limit), since a single contact is already unstable.
TEST(App, TimeStepBeyondSingleContactLimitRefused) {
  for (const char* integrator : {"gear", "verlet"}) {
    TempDir d;
    const auto f = d.write("unstable.toml", std::string("[sample]\nn = 400\n[numerics]\nintegrator = \"") +
                                                integrator + "\"\ndt_fraction = 1.0\n");
    const auto out = d.path / "out";
    int rc = 0;
    const std::string text = app_output(f + " -o " + out.string() + " --no-figures", &rc);
    EXPECT_EQ(rc, 2) << text;
    EXPECT_NE(text.find("unstable.toml:5: [numerics] dt_fraction = 1"), std::string::npos) << text;
    EXPECT_NE(text.find("stability limit"), std::string::npos) << text;
    EXPECT_FALSE(fs::exists(out)) << integrator;
  }
}

// Gear at dt_fraction 0.15 with damping: stable for one contact (0.43 of its limit) but
// beyond the measured limit of dense packings: the run goes ahead with a warning.
TEST(App, TimeStepNearPackingLimitWarns) {
  TempDir d;
  const auto f = d.write("near.toml", "[sample]\nn = 30\n[numerics]\ndt_fraction = 0.15\n[shake]\ntime = 0.5\n"
                                      "[compress]\nmax_time = 1\n[biaxial]\nenabled = false\n");
  int rc = -1;
  const std::string text = app_output(f + " -o " + (d.path / "out").string() + " --no-figures", &rc);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("warning: [numerics] dt_fraction = 0.15 is 0.43 of the gear scheme's stability limit for a "
                      "single contact's normal (damped) mode"), std::string::npos) << text;
}

TEST(App, HelpListsOptions) {
  int rc = -1;
  const std::string text = app_output("--help", &rc);
  EXPECT_EQ(rc, 0);
  for (const char* opt : {"--output", "--threads", "--no-figures", "scene"})
    EXPECT_NE(text.find(opt), std::string::npos) << opt;
}
#endif
