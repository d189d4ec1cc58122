// Cohesive bonds and their breakage (micro-cracks). The bonds are the cohesive
// contacts of the state at the start of biaxial loading ("iso"), followed by their
// image shift in the reference configuration; a bond is broken in a later state when
// that pair is no longer a cohesive contact there (cohesion is lost irreversibly).
// Without the iso state the touching non-cohesive contacts stand in for broken bonds.
#pragma once

#include <vector>

#include "pairs.hpp"

namespace analysis {

struct Bond {
  int i = 0, j = 0;  // i < j
  Int2 k{0, 0};      // image shift of j in the reference configuration
};

std::vector<Bond> bonds_of(const Snapshot& iso);

struct BrokenBonds {
  bool from_bonds = true;         // false: the non-cohesive contacts stand in
  int bonds = 0;                  // bonds at the start (0 when unknown)
  std::vector<Vec2> where;        // reduced midpoint of each broken bond, current state, in [0,1)
  std::vector<int> i, j;          // global ids
  std::vector<int> per_particle_bonds, per_particle_broken;  // by global id
  std::vector<double> broken_share() const;  // per particle broken / bonds (NaN for none)
};

BrokenBonds broken_bonds(const std::vector<Bond>& bonds, const Snapshot& sn);
BrokenBonds broken_from_contacts(const Snapshot& sn);

}  // namespace analysis
