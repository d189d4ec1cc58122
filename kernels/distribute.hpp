// A Simulation spread over the ranks of a Comm (MPI) and brought back together: the
// bridge between the step loop, which runs on each rank's share, and what reads or
// writes the whole system (samples, checkpoints, state files).
#pragma once
#include "comm.hpp"
#include "simulation.hpp"

namespace dem {

// sim holds every particle (the same copy on every rank, with its list and history):
// afterwards this rank's share with its ghosts and list, and sim.halo set. The grid is
// px x py when given (px py = ranks), else choose_grid's. One rank: nothing changes.
void distribute(Simulation& sim, const Comm& comm, int px = 0, int py = 0);

// Every particle, in global-id order, with a list built afresh over them and the
// history (springs, bonds, contact flags, pair forces) of every pair: on rank 0 (the
// other ranks get an empty Simulation). Collective. Without a halo: a copy of sim.
Simulation gather(const Simulation& sim);

}  // namespace dem
