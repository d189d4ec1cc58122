// Displacement fluctuation du = u - eps . r from the start of biaxial loading (paper
// eq. 4), with u unwrapped across the periodic boundary: the cell's homogeneous
// deformation gradient is F = h h_ref^-1, so eps = F - I and, with r0 = h_ref s0 and
// u = h (s + im) - r0, du = u - (F - I) r0 = h (s + im - s0).
#pragma once

#include <vector>

#include "snapshot.hpp"

namespace analysis {

// From the reduced coordinates (exact; what the app writes as dux, duy).
Vec2 fluctuation(const Mat2& h, const Vec2& s, const Int2& im, const Vec2& s0);
// The same from real quantities: u - (h h_ref^-1 - I) r0.
Vec2 fluctuation_from_displacement(const Mat2& h, const Mat2& h_ref, const Vec2& s, const Int2& im, const Vec2& s0);

std::vector<Vec2> fluctuations(const Snapshot& sn);  // by global id

// Largest |du_computed - du_file| over the particles (a consistency check of a snapshot).
double fluctuation_file_mismatch(const Snapshot& sn);

}  // namespace analysis
