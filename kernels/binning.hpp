// Cell-list binning in reduced coordinates. Bins tile [0,1)^2; a bin is at least one
// cutoff wide in real space along each perpendicular width, so every pair within the
// cutoff sits in the same or an adjacent bin. Directions too narrow for three bins use
// a single bin (the minimum image then resolves the periodic copies).
#pragma once
#include "cell.hpp"
#include "particles.hpp"

namespace dem {

struct Bins {
  int nx = 1, ny = 1;
  View1<int> of;        // bin of each particle
  View1<int> offsets;   // nx*ny+1
  View1<int> members;   // particle indices, grouped by bin, ascending within a bin
};

// Wraps s into [0,1) (counting images) and bins the particles. Throws if the cutoff is
// not below half the smallest cell width (the minimum image would be ambiguous).
void bin_particles(Particles& p, const Cell& cell, real cutoff, Bins& bins);

}  // namespace dem
