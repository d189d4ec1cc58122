#include "kernel_timer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

#include "types.hpp"

namespace dem::profile {

namespace {

using Clock = std::chrono::steady_clock;
namespace KT = Kokkos::Tools::Experimental;

struct Open {
  std::string name;
  Clock::time_point t0;
};
struct State {
  KT::EventSet before{};                   // the callbacks in place when the timer started
  bool on = false;
  std::vector<Open> open;                  // host kernels do not nest; a stack all the same
  std::map<std::string, KernelTime> times;
} g;

void begin(const char* name) { g.open.push_back({name, Clock::now()}); }
void end() {
  if constexpr (!Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible) ExecSpace().fence();
  if (g.open.empty()) return;
  const double dt = std::chrono::duration<double>(Clock::now() - g.open.back().t0).count();
  KernelTime& t = g.times[g.open.back().name];
  if (t.name.empty()) t.name = g.open.back().name;
  ++t.calls;
  t.seconds += dt;
  g.open.pop_back();
}

// The user's library sees each event first at the start and last at the end, so that its
// own timing excludes ours. One pair of callbacks per kind of kernel (for, reduce, scan),
// told apart by the EventSet member that holds the user's callback.
template <auto Begin>
void begin_kernel(const char* n, uint32_t dev, uint64_t* id) {
  if (g.before.*Begin) (g.before.*Begin)(n, dev, id);
  begin(n);
}
template <auto End>
void end_kernel(uint64_t id) {
  end();
  if (g.before.*End) (g.before.*End)(id);
}

}  // namespace

void start() {
  if (!g.on) g.before = KT::get_callbacks();
  g.on = true;
  g.open.clear();
  g.times.clear();
  KT::set_begin_parallel_for_callback(begin_kernel<&KT::EventSet::begin_parallel_for>);
  KT::set_end_parallel_for_callback(end_kernel<&KT::EventSet::end_parallel_for>);
  KT::set_begin_parallel_reduce_callback(begin_kernel<&KT::EventSet::begin_parallel_reduce>);
  KT::set_end_parallel_reduce_callback(end_kernel<&KT::EventSet::end_parallel_reduce>);
  KT::set_begin_parallel_scan_callback(begin_kernel<&KT::EventSet::begin_parallel_scan>);
  KT::set_end_parallel_scan_callback(end_kernel<&KT::EventSet::end_parallel_scan>);
}

void stop() {
  if (!g.on) return;
  KT::set_callbacks(g.before);
  g.on = false;
}

std::vector<KernelTime> kernel_times() {
  std::vector<KernelTime> v;
  for (const auto& [name, t] : g.times) v.push_back(t);
  std::sort(v.begin(), v.end(), [](const KernelTime& a, const KernelTime& b) { return a.seconds > b.seconds; });
  return v;
}

std::string table(const std::vector<KernelTime>& times, double wall_seconds) {
  std::string out;
  char line[256];
  double in_kernels = 0;
  size_t w = 24;
  for (const auto& t : times) { in_kernels += t.seconds; w = std::max(w, t.name.size()); }
  std::snprintf(line, sizeof line, "%-*s %10s %10s %10s %7s\n", int(w), "kernel", "calls", "total s", "mean us", "share");
  out += line;
  auto row = [&](const std::string& name, long calls, double s) {
    std::snprintf(line, sizeof line, "%-*s %10ld %10.3f %10.2f %6.1f%%\n", int(w), name.c_str(), calls, s,
                  calls > 0 ? 1e6 * s / double(calls) : 0.0, wall_seconds > 0 ? 100 * s / wall_seconds : 0.0);
    out += line;
  };
  for (const auto& t : times) row(t.name, t.calls, t.seconds);
  row("(outside kernels)", 0, std::max(0.0, wall_seconds - in_kernels));
  return out;
}

std::string csv(const std::vector<KernelTime>& times, double wall_seconds) {
  std::string out = "kernel,calls,total_s,mean_s,share\n";
  char line[320];
  for (const auto& t : times) {
    std::snprintf(line, sizeof line, "\"%s\",%ld,%.9g,%.9g,%.6g\n", t.name.c_str(), t.calls, t.seconds,
                  t.calls > 0 ? t.seconds / double(t.calls) : 0.0, wall_seconds > 0 ? t.seconds / wall_seconds : 0.0);
    out += line;
  }
  return out;
}

}  // namespace dem::profile
