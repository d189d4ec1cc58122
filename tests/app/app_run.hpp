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

// timeseries.csv: its data rows as text fields, and the columns by name.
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
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::istringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) fields.push_back(x);
    if (t.names.empty()) t.names = fields;
    else t.rows.push_back(fields);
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

// A small scene through every stage (64 disks: shaking, compression, bonding, loading
// to 1 % with friction and cohesion; a second or two). sample_keys: extra [sample] lines.
inline std::string small_scene(const std::string& sample_keys = "", const std::string& sigma0 = "1") {
  return "[sample]\nn = 64\nseed = 3\n" + sample_keys +
         "[shake]\ntime = 2\n"
         "[compress]\nsigma0 = " + sigma0 + "\nstress_tolerance = 1e-2\nke_ratio = 1e-3\nunbalanced = 1e-2\n"
         "max_time = 300\n"
         "[biaxial]\ninertial_number = 1e-3\nfinal_strain = 0.01\nsnapshots = [0.005]\noutput_strain = 1e-3\n"
         "[output]\ncheckpoint_minutes = 0\n";
}

#ifdef DEM_BIAXIAL_EXE
// Runs dem-biaxial with `args`, returns stdout+stderr; *rc gets the exit status.
inline std::string app_output(const std::string& args, int* rc) {
  const std::string cmd = std::string(DEM_BIAXIAL_EXE) + " " + args + " 2>&1";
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
