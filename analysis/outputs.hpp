// Per-state output files: RUN/analysis/<label>/{particles,segments,broken}.csv and
// RUN/vtk/<label>_{particles,contacts,cell}.vtp.
#pragma once

#include <string>
#include <vector>

#include "bonds.hpp"
#include "chains.hpp"
#include "local_strain.hpp"

namespace analysis {

struct StateFields {
  const Snapshot* sn = nullptr;
  std::vector<Vec2> du;            // displacement fluctuation, by gid
  LocalStrain strain;              // since the start of biaxial loading
  LocalStrain strain_inc;          // since the previous state (empty for the first)
  BrokenBonds broken;
  std::vector<char> in_band;       // by gid
  std::vector<char> broken_in_band;  // per broken bond
  std::vector<int> contacts;       // touching contacts per particle
};

std::vector<int> contacts_per_particle(const Snapshot& sn);

std::string particles_csv(const StateFields& st);
std::string segments_csv(const Snapshot& sn, const std::vector<Segment>& seg);
std::string broken_csv(const StateFields& st);
std::string particles_vtp(const StateFields& st);
std::string contacts_vtp(const Snapshot& sn, const std::vector<Segment>& seg);
std::string cell_vtp(const Snapshot& sn);

}  // namespace analysis
