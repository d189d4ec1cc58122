// dem-biaxial: runs a scene (a sample and a list of stages: docs/scene.md) and writes
// results and figures into an output folder; --resume continues an interrupted run
// from its checkpoint. Built with DEM_MPI, `mpirun -np P dem-biaxial SCENE` spreads the
// particles over P ranks (docs/mpi.md).
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "build_info.hpp"
#include "checkpoint.hpp"
#include "comm.hpp"
#include "run.hpp"
#include "scene.hpp"
#include "signals.hpp"
#include "types.hpp"

namespace {

#ifdef DEM_MPI
struct Ranks {
  Ranks(int* argc, char*** argv) { MPI_Init(argc, argv); }
  ~Ranks() { MPI_Finalize(); }
  dem::Comm world() const { return dem::Comm(MPI_COMM_WORLD); }
};
// An error on one rank while the others wait in a collective: stop them all (never a hang).
[[noreturn]] void abort_all(const dem::Comm& comm, const std::string& what) {
  std::cerr << "\nerror on rank " << comm.rank() << " of " << comm.size() << ": " << what << "\n" << std::flush;
  MPI_Abort(MPI_COMM_WORLD, 1);
  std::abort();
}
#else
struct Ranks {
  Ranks(int*, char***) {}
  dem::Comm world() const { return {}; }
};
[[noreturn]] void abort_all(const dem::Comm&, const std::string&) { std::abort(); }
#endif

}  // namespace

int main(int argc, char** argv) {
  const Ranks ranks(&argc, &argv);
  const dem::Comm world = ranks.world();
  // Errors that every rank meets alike (the scene, the checkpoint) are printed by rank 0.
  static std::ostream silent(nullptr);
  std::ostream& err = world.rank() == 0 ? std::cerr : silent;
  CLI::App cli{"dem-biaxial: periodic 2D DEM cell test (a scene's stages: shaking, compression, biaxial, shear, ...)"};
  std::string scene_file, outdir, resume;
  int threads = 0;
  bool no_figures = false, check = false, profile = false;
  cli.add_option("scene", scene_file, "Scene file (TOML), documented in docs/scene.md");
  cli.add_option("-o,--output", outdir, "Output folder (default: results/<scene name>)");
  cli.add_option("--resume", resume, "Continue the interrupted run in this output folder from its checkpoint.bin");
  cli.add_option("--threads", threads, "Host threads for the OpenMP backend (default: all cores)")->check(CLI::Range(1, 4096));
  cli.add_flag("--no-figures", no_figures, "Do not draw figures at the end of the run");
  cli.add_flag("--profile", profile, "Time every kernel: calls, total and mean time, share of the stages' wall time (printed, and profile.csv in the output folder)");
  cli.add_flag("--check", check, "Only validate: the scene and every check a run makes before it writes (the sample, the time step, the stages' lengths); exit 0 if valid, 2 with file:line: key: why if not");
  CLI11_PARSE(cli, argc, argv);
  if (scene_file.empty() == resume.empty()) {
    std::cerr << "error: give a scene file, or --resume OUTDIR (not both)\n" << cli.help();
    return 2;
  }

  app::Scene scene;
  std::optional<app::ckpt::Records> checkpoint;
  try {
    if (!resume.empty()) {
      if (!outdir.empty() && outdir != resume) throw std::runtime_error("--resume continues in its own folder; drop -o");
      outdir = resume;
      checkpoint = app::read_checkpoint(app::checkpoint_path(resume));
      scene = app::parse_scene(checkpoint->text("run.scene"), checkpoint->text("run.scene_file"), false);
    } else {
      scene = app::load_scene(scene_file);
    }
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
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
  // Unbound threads unless the user says otherwise: on a shared machine a bound thread
  // waits for its core. libgomp's own default is the same; setting it tells Kokkos so,
  // which otherwise warns on every run.
  setenv("OMP_PROC_BIND", "false", 0);
  std::vector<char*> kargv;
  for (auto& a : kargs) kargv.push_back(a.data());
  int kargc = int(kargv.size());
  Kokkos::initialize(kargc, kargv.data());
  app::install_stop_handlers();
  int rc = 0;
  try {
    app::RunOptions opt;
    opt.outdir = outdir;
    opt.figures = !no_figures;
    opt.profile = profile;
    opt.resume = checkpoint ? &*checkpoint : nullptr;
    opt.check_only = check;
    const std::string script = std::string(DEM_SOURCE_DIR) + "/scripts/figures.py";
    if (std::filesystem::exists(script)) opt.figure_script = script;
    if (std::filesystem::exists("/usr/bin/python3")) opt.python = "/usr/bin/python3";
    rc = app::run_biaxial(scene, opt, world);
  } catch (const app::Interrupted& e) {
    err << "\n" << e.what() << "\n";
    rc = 128 + e.signal;
  } catch (const app::SceneError& e) {
    err << "\nerror: " << e.what() << "\n";
    rc = 2;
  } catch (const app::ckpt::CheckpointError& e) {
    err << "\nerror: " << e.what() << "\n";
    rc = 2;
  } catch (const app::Blowup& e) {
    err << "\nerror: " << e.what() << "\n";
    rc = 1;
  } catch (const std::exception& e) {
    if (world.size() > 1) abort_all(world, e.what());
    std::cerr << "\nerror: " << e.what() << "\n";
    rc = 1;
  }
  Kokkos::finalize();
  return rc;
}
