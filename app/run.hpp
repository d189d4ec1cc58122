// The biaxial protocol: sample generation, shaking, isotropic compression, biaxial
// loading. Writes timeseries.csv, summary.json and state/ into the output folder.
#pragma once
#include <string>

#include "scene.hpp"

namespace app {

struct RunOptions {
  std::string outdir;
  bool figures = true;
  std::string figure_script;  // scripts/figures.py, found next to the executable's source
  std::string python = "python3";  // Debian's /usr/bin/python3 (matplotlib) where present
};

// Returns the process exit code.
int run_biaxial(const Scene& scene, const RunOptions& opt);

}  // namespace app
