// A run of a scene: the sample (generated or read from a state), then the scene's stages
// through the protocol library, this file being the protocol's sink. Writes
// timeseries.csv, summary.json, state/, run.log and checkpoint.bin into the output folder.
#pragma once
#include <stdexcept>
#include <string>

#include "checkpoint_format.hpp"
#include "comm.hpp"
#include "scene.hpp"

namespace app {

struct RunOptions {
  std::string outdir;
  bool figures = true;
  bool profile = false;       // time every kernel (profile.csv, dem::profile)
  std::string figure_script;  // scripts/figures.py, found next to the executable's source
  std::string python = "python3";  // Debian's /usr/bin/python3 (matplotlib) where present
  const ckpt::Records* resume = nullptr;  // continue from this checkpoint
  bool check_only = false;    // every check of the setup (sample, time step, stage lengths), then stop: writes nothing
};

// The run stopped on a numerical instability (every rank alike: a state was written).
struct Blowup : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Where a run keeps its checkpoint.
inline std::string checkpoint_path(const std::string& outdir) { return outdir + "/checkpoint.bin"; }

// Returns the process exit code. Over several ranks (comm), each runs its share of the
// particles and rank 0 writes.
int run_biaxial(const Scene& scene, const RunOptions& opt, const dem::Comm& comm = dem::Comm());

}  // namespace app
