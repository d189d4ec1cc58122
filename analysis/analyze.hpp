// dem-analyze: every state of a run folder analysed; writes RUN/analysis/, RUN/vtk/
// and merges bands, fabric, sizes into RUN/summary.json. docs/analysis.md.
#pragma once

#include <string>

#include "bands.hpp"

namespace analysis {

struct AnalyzeOptions {
  std::string band_state;       // state whose bands go into summary.json (default final, else the last)
  std::string field = "eps_q";  // band field: eps_q, eps_q_inc or broken
  double gap = 0.5;             // local-strain neighbours: surface gap below this in the reference (<d> units)
  BandOptions bands;
  bool vtk = true;
  bool summary = true;
  bool quiet = false;
};

int analyze_run(const std::string& run_dir, const AnalyzeOptions& opt);  // throws std::runtime_error

}  // namespace analysis
