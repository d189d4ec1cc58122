// Micro-cracks against the shear bands: how many broken bonds lie inside the bands,
// compared with the bands' share of the area and with the bonds there.
#pragma once

#include <vector>

#include "bands.hpp"
#include "bonds.hpp"

namespace analysis {

struct CrackStats {
  int broken = 0, broken_inside = 0;
  int bonds = 0, bonds_inside = 0;  // bonds at the start, midpoints in the current state
  double area_fraction = 0;         // of the bands
  double broken_fraction_inside() const;  // broken_inside / broken
  double enrichment() const;              // broken_fraction_inside / area_fraction
  double broken_share_inside() const;     // broken_inside / bonds_inside
  double broken_share_outside() const;
};

// bond_where: reduced midpoints of all bonds in the current state (bond_midpoints).
CrackStats crack_stats(const BandResult& bands, const BrokenBonds& broken, const std::vector<Vec2>& bond_where);

// Reduced midpoints (in [0,1)) of bonds in state sn.
std::vector<Vec2> bond_midpoints(const std::vector<Bond>& bonds, const Snapshot& sn);
// Same for the contacts of sn (the stand-in when there are no bonds).
std::vector<Vec2> contact_midpoints(const Snapshot& sn);

}  // namespace analysis
