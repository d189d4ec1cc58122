// dem-analyze RUN_DIR: analysis of a dem-biaxial run folder (docs/analysis.md).
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "analyze.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"dem-analyze: local strain, shear bands, fabric, broken bonds and VTK files of a dem-biaxial run"};
  std::string run;
  analysis::AnalyzeOptions opt;
  bool no_vtk = false, no_summary = false;
  cli.add_option("run", run, "Run folder (with state/, summary.json)")->required()->check(CLI::ExistingDirectory);
  cli.add_option("--state", opt.band_state, "State whose bands go into summary.json (default: final, else the last)");
  cli.add_option("--field", opt.field, "Band field: eps_q (default), eps_q_inc or broken")
      ->check(CLI::IsMember({"eps_q", "eps_q_inc", "broken"}));
  cli.add_option("--gap", opt.gap, "Local strain neighbours: surface gap below this (<d>), default 0.5")
      ->check(CLI::Range(0.0, 5.0));
  cli.add_option("--pmax", opt.bands.pmax, "Admissible directions h (p, q) with |p|, |q| <= pmax, default 3")
      ->check(CLI::Range(1, 12));
  cli.add_option("--sigma", opt.bands.profile.sigma, "Band profile smoothing (<d>), default 0.75")->check(CLI::Range(0.05, 20.0));
  cli.add_flag("--no-vtk", no_vtk, "Do not write RUN/vtk/");
  cli.add_flag("--no-summary", no_summary, "Do not merge into RUN/summary.json");
  cli.add_flag("-q,--quiet", opt.quiet, "No progress lines");
  CLI11_PARSE(cli, argc, argv);
  opt.vtk = !no_vtk;
  opt.summary = !no_summary;
  try {
    return analysis::analyze_run(run, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem-analyze: error: %s\n", e.what());
    return 1;
  }
}
