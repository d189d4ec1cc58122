// What the app tests share: a temporary folder and running dem-biaxial.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace apptest {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("dem-app-test-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(counter()++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  static int& counter() { static int c = 0; return c; }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

// timeseries.csv: its header (the first line) and data rows as text fields, and the
// columns by name.
struct Timeseries {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> rows;
  size_t col(const std::string& name) const {
    for (size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return k;
    return names.size();
  }
};
inline Timeseries parse_timeseries(const std::string& text) {
  std::istringstream in(text);
  Timeseries t;
  bool header = true;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::istringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) fields.push_back(x);
    if (header) t.names = fields;
    else if (!line.empty()) t.rows.push_back(fields);
    header = false;
  }
  return t;
}

inline std::string read_file(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
inline Timeseries read_timeseries(const fs::path& f) { return parse_timeseries(read_file(f)); }

// The loading stage alone (after a settle stage, or from its iso state).
inline std::string loading_stage(const std::string& strain = "0.01", const std::string& snapshots = "[0.005]") {
  return "[[stage]]\nname = \"biaxial\"\nmu = 0.5\nzeta = 0.1\ncohesion = 1.0\nxx = { inertial = 1e-3 }\n"
         "yy = { stress = 1 }\ncell_mass = 0.002\nuntil = { eps11 = " + strain + " }\n"
         "output = { every = 1e-3, snapshots = " + snapshots + ", peak_state = \"peak\", end_state = \"final\" }\n";
}

// The stages of scenes/quick.toml (the former default protocol) with lighter criteria,
// for a small scene: shaking, frictionless compression to sigma0, bonding and
// re-equilibration with friction and cohesion (state iso, the strain reference), and
// loading named "biaxial" (eps11 at I = 1e-3 to `strain`, sigma22 at sigma0; rows every
// 0.1 %; states peak and final). `snapshots`: the loading's snapshots array.
inline std::string small_stages(const std::string& strain = "0.01", const std::string& snapshots = "[0.005]") {
  const std::string eq = "until = { equilibrium = { stress_tolerance = 1e-2, ke_ratio = 1e-3, unbalanced = 1e-2 }, time = 300 }\n";
  return "[[stage]]\nname = \"shake\"\nkind = \"shake\"\nvelocity = 1.0\nuntil = { time = 2 }\noutput = { rows = 20 }\n"
         "[[stage]]\nname = \"compress\"\nzeta = 0.1\nxx = { stress = 1 }\nyy = { stress = 1 }\ncell_mass = 1\n"
         "cell_damping = 0.1\nmax_strain_rate = 1e-2\n" + eq + "output = { every_steps = 2000 }\n"
         "[[stage]]\nname = \"settle\"\nmu = 0.5\nzeta = 0.1\ncohesion = 1.0\nbonds = \"all\"\nxx = { stress = 1 }\n"
         "yy = { stress = 1 }\ncell_mass = 1\ncell_damping = 0.1\n" + eq +
         "output = { every_steps = 2000, end_state = \"iso\" }\nset_reference = true\n" + loading_stage(strain, snapshots);
}
// A small scene through every stage (64 disks: shaking, compression, bonding, loading
// to 1 % with friction and cohesion; a second or two). units_keys: extra [units] lines
// (mean_diameter, density); sigma0: [units] sigma0.
inline std::string small_scene(const std::string& units_keys = "", const std::string& sigma0 = "1") {
  return "[units]\nsigma0 = " + sigma0 + "\n" + units_keys + "[sample]\nn = 64\nseed = 3\n"
         "[output]\ncheckpoint_minutes = 0\n" + small_stages();
}

// `s` as one word of a POSIX shell command line (single quotes; a quote as '\'').
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

#ifdef DEM_BIAXIAL_EXE
// Runs dem-biaxial with `args` (a shell command line's words), returns stdout+stderr;
// *rc gets the exit status. The executable's path may hold spaces (any checkout path).
inline std::string app_output(const std::string& args, int* rc) {
  const std::string cmd = shell_quote(DEM_BIAXIAL_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  if (!p) { *rc = -1; return text; }
  char buf[512];
  while (fgets(buf, sizeof buf, p)) text += buf;
  const int st = pclose(p);
  *rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return text;
}
inline int run_app(const std::string& args) {
  int rc = 0;
  app_output(args + " --no-figures", &rc);
  return rc;
}
#endif

}  // namespace apptest
