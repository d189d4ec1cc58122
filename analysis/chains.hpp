// Force-chain segments of a state: each contact as a segment from the centre of i to
// the centre of (the nearest image of) j; a contact that leaves the cell is drawn a
// second time from the image of i to j, so that it shows on both sides of the boundary.
#pragma once

#include <vector>

#include "snapshot.hpp"

namespace analysis {

struct Segment {
  Vec2 a{0, 0}, b{0, 0};
  int contact = 0;  // index in Snapshot::c
  bool copy = false;  // the second drawing of a boundary-crossing contact
};

// True when the real point x lies outside the cell h [0,1)^2 (with a tolerance).
bool outside_cell(const Mat2& h, const Vec2& x);

std::vector<Segment> contact_segments(const Snapshot& sn);

}  // namespace analysis
