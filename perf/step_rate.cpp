// dem-step-rate [--profile] CHECKPOINT K...: the whole biaxial step of BM_BiaxialStep (the dense
// state of CHECKPOINT tiled k x k) timed without Google Benchmark, for machines that
// lack it (the offline GPU check, perf/gpu/run.sh). Per k: particles, the median
// particle-steps/s of five windows of DEM_STEP_RATE_STEPS / 5 steps (default 1000 in
// all, BM_BiaxialStep's window) with their range, steps per neighbour build, and the
// peak of the memory allocated in each Kokkos memory space while the system lived.
// --profile: the kernel timer's table of the timed windows (dem::profile).
// DEM_MPI builds, under mpirun: the state spread over the ranks (dem::distribute), the
// rate over all of them, and each rank's ghosts against the surface-to-volume model.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#ifdef DEM_MPI
#include <mpi.h>
#endif

#include "decomposition.hpp"
#include "distribute.hpp"
#include "halo.hpp"
#include "kernel_timer.hpp"
#include "tiled_state.hpp"

namespace {

namespace KT = Kokkos::Tools::Experimental;

// Bytes allocated per memory space, now and at the peak, from Kokkos's allocation events.
struct Memory {
  std::map<std::string, long long> now, peak;
} g_mem;
std::map<const void*, std::pair<std::string, long long>> g_live;

void on_alloc(Kokkos::Profiling::SpaceHandle h, const char*, const void* ptr, uint64_t size) {
  const std::string space = h.name;
  g_live[ptr] = {space, (long long)size};
  g_mem.peak[space] = std::max(g_mem.peak[space], g_mem.now[space] += (long long)size);
}
void on_free(Kokkos::Profiling::SpaceHandle, const char*, const void* ptr, uint64_t) {
  const auto it = g_live.find(ptr);
  if (it == g_live.end()) return;  // allocated before the meter started
  g_mem.now[it->second.first] -= it->second.second;
  g_live.erase(it);
}

std::string peaks() {
  std::string s;
  char b[96];
  for (const auto& [space, bytes] : g_mem.peak) {
    std::snprintf(b, sizeof b, "%s%s %.1f MiB", s.empty() ? "" : ", ", space.c_str(), double(bytes) / 1048576.0);
    s += b;
  }
  return s;
}

// Ghosts a rank receives by the surface-to-volume model: the particles (at the mean
// density) in its halo, strips of the reduced widths w along the region's sides and its
// corners.
double model_ghosts(const dem::Decomposition& g, dem::Vec2 w, double n_per_rank) {
  const double x = g.px > 1 ? 2 * w.x * g.px : 0, y = g.py > 1 ? 2 * w.y * g.py : 0;
  const double corners = g.px > 1 && g.py > 1 ? 4 * w.x * w.y * g.px * g.py : 0;
  return n_per_rank * (x + y + corners);
}

void rate(const std::string& checkpoint, int k, long steps, bool profile, const dem::Comm& comm) {
  g_mem.peak = g_mem.now;  // this size's peak, over what is still allocated
  dem::Simulation sim;
  perf::make_tiled(checkpoint, k, sim);
  const long n = sim.p.n;
  dem::distribute(sim, comm);
  sim.run(50);  // settle the list and the history, as BM_BiaxialStep
  Kokkos::fence();
  comm.max(0);  // every rank here before the clock starts
  const int windows = 5, builds0 = sim.nl.builds;
  const long per = std::max(1L, steps / windows);
  std::vector<double> r;
  if (profile) dem::profile::start();
  const auto t_all = std::chrono::steady_clock::now();
  for (int w = 0; w < windows; ++w) {
    const auto t0 = std::chrono::steady_clock::now();
    sim.run(per);
    Kokkos::fence();
    comm.max(0);
    r.push_back(double(n) * double(per) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  if (profile) dem::profile::stop();
  std::sort(r.begin(), r.end());
  const int builds = sim.nl.builds - builds0;
  const std::string per_build = builds > 0 ? std::to_string(long(per * windows / builds)) + " steps per neighbour build"
                                           : "no neighbour build";
  std::string ranks;
  if (sim.halo) {
    const dem::Decomposition& g = sim.halo->grid();
    const double ghosts = sim.halo->ghosts(), mean = comm.sum(ghosts) / comm.size(), most = comm.max(ghosts);
    const double model = model_ghosts(g, dem::reduced_widths(sim.cell, 2 * sim.nl.r_max + sim.nl.skin),
                                      double(n) / comm.size());
    char b[320];
    std::snprintf(b, sizeof b, "; %d ranks (%d x %d): ghosts per rank %.0f (largest %.0f, surface-to-volume model %.0f), "
                  "%.1f kB received per rank and step", comm.size(), g.px, g.py, mean, most, model, mean * 5 * 8 / 1e3);
    ranks = b;
  }
  if (comm.rank() != 0) return;
  std::printf("k %d: %ld disks, %ld steps, %.4g particle-steps/s (windows %.4g-%.4g), %s; peak memory: %s%s\n", k, n,
              per * windows, r[windows / 2], r.front(), r.back(), per_build.c_str(), peaks().c_str(), ranks.c_str());
  if (profile) std::printf("%s", dem::profile::table(dem::profile::kernel_times(), wall).c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
#ifdef DEM_MPI
  MPI_Init(&argc, &argv);
  const dem::Comm comm(MPI_COMM_WORLD);
#else
  const dem::Comm comm;
#endif
  Kokkos::initialize(argc, argv);
  int rc = 0;
  const bool profile = argc > 1 && std::string(argv[1]) == "--profile";
  if (profile) --argc, ++argv;
  if (argc < 3) {
    std::fprintf(stderr, "usage: dem-step-rate [--profile] CHECKPOINT K... (perf/state.sh makes the checkpoint)\n");
    rc = 2;
  } else {
    KT::set_allocate_data_callback(on_alloc);
    KT::set_deallocate_data_callback(on_free);
    const char* s = std::getenv("DEM_STEP_RATE_STEPS");
    const long steps = s ? std::atol(s) : 1000;
    try {
      for (int a = 2; a < argc; ++a) rate(argv[1], std::atoi(argv[a]), steps, profile, comm);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "dem-step-rate: %s\n", e.what());
      rc = 1;
    }
  }
  Kokkos::finalize();
#ifdef DEM_MPI
  MPI_Finalize();
#endif
  return rc;
}
