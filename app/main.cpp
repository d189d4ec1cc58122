// dem-biaxial: runs a biaxial scene (preparation, isotropic compression, biaxial
// loading) and writes results and figures into an output folder.
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "run.hpp"
#include "scene.hpp"
#include "types.hpp"

#ifndef DEM_SOURCE_DIR
#define DEM_SOURCE_DIR "."
#endif

int main(int argc, char** argv) {
  CLI::App cli{"dem-biaxial: periodic 2D DEM biaxial test (isotropic compression, then biaxial loading)"};
  std::string scene_file, outdir;
  int threads = 0;
  bool no_figures = false;
  cli.add_option("scene", scene_file, "Scene file (TOML), documented in docs/scene.md")->required();
  cli.add_option("-o,--output", outdir, "Output folder (default: results/<scene name>)");
  cli.add_option("--threads", threads, "Host threads for the OpenMP backend (default: all cores)")->check(CLI::Range(1, 4096));
  cli.add_flag("--no-figures", no_figures, "Do not draw figures at the end of the run");
  CLI11_PARSE(cli, argc, argv);

  app::Scene scene;
  try {
    scene = app::load_scene(scene_file);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  if (outdir.empty()) outdir = "results/" + std::filesystem::path(scene_file).stem().string();

  // Kokkos reads its own options from argv; pass the thread count that way (3.4 and 4.x).
  std::vector<std::string> kargs{argv[0]};
#if KOKKOS_VERSION >= 30700
  if (threads > 0) kargs.push_back("--kokkos-num-threads=" + std::to_string(threads));
#else
  if (threads > 0) kargs.push_back("--kokkos-threads=" + std::to_string(threads));
#endif
  std::vector<char*> kargv;
  for (auto& a : kargs) kargv.push_back(a.data());
  int kargc = int(kargv.size());
  Kokkos::initialize(kargc, kargv.data());
  int rc = 0;
  try {
    app::RunOptions opt;
    opt.outdir = outdir;
    opt.figures = !no_figures;
    const std::string script = std::string(DEM_SOURCE_DIR) + "/scripts/figures.py";
    if (std::filesystem::exists(script)) opt.figure_script = script;
    if (std::filesystem::exists("/usr/bin/python3")) opt.python = "/usr/bin/python3";
    rc = app::run_biaxial(scene, opt);
  } catch (const std::exception& e) {
    std::cerr << "\nerror: " << e.what() << "\n";
    rc = 1;
  }
  Kokkos::finalize();
  return rc;
}
