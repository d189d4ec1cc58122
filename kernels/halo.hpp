// Domain decomposition over ranks (MPI): this rank's share of the particles, the ghost
// (halo) copies of the neighbours' particles that its pairs reach, and their upkeep.
//
// At a rebuild (redistribute): the owned particles are wrapped into the unit cell and
// those now in another rank's region move there with every registered field and the
// history of their pairs; then ghosts are exchanged in two phases, x then y, the second
// forwarding the first's ghosts, so that corner regions need no messages of their own.
// A ghost is every particle within the neighbour cutoff 2 r_max + skin, measured in the
// current cell, of this rank's region. Between rebuilds (update_ghosts) the ghosts'
// positions, velocities and spins follow their owners, in the same swaps.
#pragma once
#include <vector>

#include "comm.hpp"
#include "decomposition.hpp"
#include "neighbor.hpp"

namespace dem {

class Halo {
 public:
  Halo(const Comm& comm, const Decomposition& grid) : comm_(comm), grid_(grid) {}
  const Comm& comm() const { return comm_; }
  const Decomposition& grid() const { return grid_; }

  // Migration, re-sorting by bin (sort), ghosts and the neighbour list (rebuilt with the
  // carried history; nl.r_max is the largest radius over all ranks, so that every rank
  // takes the same rebuild decisions).
  void rebuild(Particles& p, NeighborList& nl, const Cell& cell, bool sort);
  // From a copy of every particle (the same on every rank) with its list: this rank's
  // share, its ghosts and its list with the pairs' history.
  void adopt(Particles& all, NeighborList& nl, const Cell& cell);
  // Between rebuilds: the ghosts' s, v, omega from their owners.
  void update_ghosts(Particles& p) const;
  // Any per-particle int field's ghost values from their owners.
  void update_ghosts(const View1<int>& field) const;
  // Ghost particles received (for the communication volume).
  int ghosts() const { return ghosts_; }

 private:
  struct Swap {
    int to = 0, from = 0;  // ranks sent to and received from
    View1<int> send;       // local indices sent
    int first = 0, count = 0;  // ghosts received at [first, first + count)
    View1<double> out, in;     // the per-step messages (kept: no allocation a step)
  };
  real largest_radius(const Particles& p) const;  // over all ranks
  // Keeps owned particles `keep` (ascending) and appends the records that arrived.
  void take(Particles& p, const std::vector<int>& keep, const std::vector<double>& arrived) const;
  void exchange_ghosts(Particles& p, const Cell& cell, real cutoff);
  // Ghosts and the list, once the owned particles [0, p.n) are this rank's.
  void finish(Particles& p, NeighborList& nl, const Cell& cell, real r_max, const CarriedHistory& carry);

  Comm comm_;
  Decomposition grid_;
  std::vector<Swap> swaps_;
  int ghosts_ = 0;
  long particles_ = 0;  // over all ranks, from adopt
};

}  // namespace dem
