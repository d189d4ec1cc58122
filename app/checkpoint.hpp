// The solver's part of a checkpoint: every array and scalar that the next time step
// reads (particles with their Gear derivatives and rebuild reference, the neighbour
// list with its pair history, the cell and its control state, the contact model,
// counters), stored exactly so that a resumed run repeats the uninterrupted one bit
// for bit on the same build, backend and thread count.
#pragma once
#include <string>

#include "checkpoint_format.hpp"
#include "simulation.hpp"
#include "state.hpp"

namespace app {

void put_simulation(ckpt::Records& r, const dem::Simulation& sim, const RunFrame& frame);
// Validates everything (shapes, index ranges, the build's real type) before it touches
// sim and frame; throws ckpt::CheckpointError naming the record.
void get_simulation(const ckpt::Records& r, dem::Simulation& sim, RunFrame& frame);

// The file: written atomically (temporary, fsync, rename, fsync of the folder).
void write_checkpoint(const std::string& path, const ckpt::Records& r);
ckpt::Records read_checkpoint(const std::string& path);

}  // namespace app
