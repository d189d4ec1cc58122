// A px x py grid of ranks over the periodic cell in reduced coordinates: rank
// ix + px iy owns the particles with s in [ix/px, (ix+1)/px) x [iy/py, (iy+1)/py). The
// regions deform with the cell, so ownership changes only when particles move.
#pragma once
#include "cell.hpp"

namespace dem {

struct Decomposition {
  int px = 1, py = 1;  // ranks along reduced x and y
  int ix = 0, iy = 0;  // this rank's column and row

  static Decomposition grid(int px, int py, int rank) { return {px, py, rank % px, rank / px}; }
  int ranks() const { return px * py; }
  int rank() const { return ix + px * iy; }
  int parts(int d) const { return d == 0 ? px : py; }
  // The rank of column cx, row cy, periodic.
  int rank_at(int cx, int cy) const { return (cx % px + px) % px + px * ((cy % py + py) % py); }
  // This rank's region along d: [lo, hi).
  real lo(int d) const { return real(d == 0 ? ix : iy) / real(parts(d)); }
  real hi(int d) const { return real((d == 0 ? ix : iy) + 1) / real(parts(d)); }
  // The rank owning a wrapped reduced position (s in [0, 1)^2; clamped, so that even a
  // position outside gives a rank).
  KOKKOS_INLINE_FUNCTION int owner(real sx, real sy) const {
    const real cx = dem::max(real(0), dem::min(sx * real(px), real(px - 1)));
    const real cy = dem::max(real(0), dem::min(sy * real(py), real(py - 1)));
    return int(cx) + px * int(cy);
  }
};

// Reduced widths of a real distance rc along x and y in cell h: the lines s_x = c and
// s_x = c + w.x (and likewise in y) are rc apart.
Vec2 reduced_widths(const Cell& cell, real rc);

// The grid of P ranks with the least halo among those whose regions are at least one
// halo wide (so that ghosts come from adjacent regions only): it minimises
// px wx + py wy, the total halo area in reduced units up to a factor 2 (a region is
// 1/px by 1/py; its halo 2 wx / py + 2 wy / px). Ties go to the smaller px. Throws if no
// grid fits.
Decomposition choose_grid(int P, const Cell& cell, real rc, int rank);

}  // namespace dem
