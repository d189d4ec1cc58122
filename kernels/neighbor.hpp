// Verlet half list (each pair once, i < j by local index) in CSR form, its transpose
// for the per-particle gather, and the per-pair contact history (tangential spring,
// cohesive flag). History is carried over a rebuild, and over a re-sort of the
// particles, by matching pairs of global ids.
#pragma once
#include "binning.hpp"

namespace dem {

struct NeighborList {
  real skin = 0;
  int n_pairs = 0;
  View1<int> offsets;     // n+1: pairs of particle i as first member
  View1<int> pair_i, pair_j;
  View1<int> t_offsets;   // n+1: pairs of particle j as second member
  View1<int> t_pairs;
  // Per-pair state.
  View1<creal> ft;        // tangential spring force (on j, along t = perp(n)); invariant under i<->j
  View1<int> cohesive;    // 1 while the bond holds
  View1<int> touching;    // 1 if in contact at the last force evaluation
  View2<creal> fij;       // force on j from i (real space)
  // Rebuild reference.
  Mat2 h_ref;
  real r_max = 0;
  Bins bins;
  int builds = 0;
  // Largest j - i over the pairs that do not wrap around the index range: how far ahead
  // of the first members the pair pass meets second members (for prefetching; < 0: not
  // known yet).
  int ahead = -1;
  // sqrt(kn meff) of each pair, for the viscous damping: a function of the radii (fixed
  // between builds: the cutoff depends on them too), the density and the stiffness, so
  // computed once for a list instead of a division and a square root a pair and step.
  // Valid while damping_version is version and kn and rho are those it was computed with.
  View1<creal> damping_scale;
  long damping_version = -1;
  real damping_kn = 0, damping_rho = 0;
  // Changes whenever the pairs do (a build, a restore from a checkpoint): what caches of
  // per-pair values (damping_scale) are checked against.
  long version = 0;
};

// (Re)builds the list. With sort, particles are first reordered by bin (locality);
// history follows the pairs through the reordering via global ids.
void build_neighbors(NeighborList& nl, Particles& p, const Cell& cell, bool sort);

// True when some pair not in the list could now be within contact range: particle
// displacements since the build plus the cell's deformation have used up the skin.
bool needs_rebuild(const NeighborList& nl, const Particles& p, const Cell& cell);
// The same test given the largest squared displacement since the build, measured in the
// cell of the build (|nl.h_ref (s - s_ref)|^2, as advance_particles returns it).
bool skin_exhausted(const NeighborList& nl, const Cell& cell, real d2max);

}  // namespace dem
