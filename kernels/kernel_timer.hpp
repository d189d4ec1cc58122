// A per-kernel timer on Kokkos's tools callbacks, for profiles without Kokkos Tools:
// while it runs, every parallel_for, parallel_reduce and parallel_scan is counted and timed
// under its name. Kokkos fences before each tools callback (the tools' default), and the
// timer fences again on a device backend, so a kernel's time is its own there too. A tools
// library the user loaded (KOKKOS_TOOLS_LIBS, KOKKOS_PROFILE_LIBRARY) keeps its events: the
// timer passes each one on.
#pragma once
#include <string>
#include <vector>

namespace dem::profile {

struct KernelTime {
  std::string name;
  long calls = 0;
  double seconds = 0;
};

// Installs the callbacks (after Kokkos::initialize) and clears the counts.
void start();
// Removes them; the counts stay readable.
void stop();
// The kernels timed since start, the longest total first.
std::vector<KernelTime> kernel_times();

// The times as an aligned table (calls, total, mean, share of wall_seconds, and the time
// outside the kernels) and as CSV (kernel,calls,total_s,mean_s,share).
std::string table(const std::vector<KernelTime>& times, double wall_seconds);
std::string csv(const std::vector<KernelTime>& times, double wall_seconds);

}  // namespace dem::profile
