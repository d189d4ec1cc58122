// meta.toml of a state snapshot (see state.hpp). No toml++ and no Kokkos in this header:
// a CUDA build compiles state_meta.cpp with the host compiler alone.
#pragma once
#include <array>
#include <cstdint>
#include <string>

namespace app {

using Mat4 = std::array<double, 4>;  // a 2x2 matrix, row-major

struct StateMeta {
  std::string label, stage;
  int64_t step = 0;
  double time = 0;
  int n = 0, contacts = 0;
  int64_t bonds_broken = 0;
  Mat4 h{}, hd{}, hdd{}, hddd{}, h_ref{}, stress{};
  double kn = 0, kt = 0, mu = 0, f0 = 0;
  double density = 1;  // rho of the disks (states written before it was kept: 1)
};

std::string format_meta(const StateMeta& m);
// Reads and checks file (format dem2d-state, version 1); throws std::runtime_error naming it.
StateMeta read_meta(const std::string& file);

}  // namespace app
