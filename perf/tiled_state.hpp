// Benchmark systems: a dense isotropic snapshot of the real protocol (2,500 disks),
// tiled k x k times. A periodic packing tiles into a valid packing of k^2 times as many
// disks with the same contacts, so every size has the same local structure.
#pragma once
#include <string>

#include "simulation.hpp"

namespace perf {

// Loads a checkpoint of a dense sample (perf/state.toml's run: build/perf-state/
// checkpoint.bin, the state just after the start of loading) and tiles it k x k into
// sim, biaxial model (friction, cohesion, rotation, damping) and stress control as in
// loading.
void make_tiled(const std::string& checkpoint, int k, dem::Simulation& sim);

}  // namespace perf
