// One state/<label>/ folder of a dem-biaxial run (particles.csv, contacts.csv,
// meta.toml; app/state.cpp writes them), read into host arrays indexed by global id.
#pragma once

#include <string>
#include <vector>

#include "geometry.hpp"

namespace analysis {

struct Particle {
  int gid = 0;
  double r = 0.5;
  Vec2 x{0, 0};     // real position h s, wrapped into the cell
  Vec2 v{0, 0};     // real velocity
  double theta = 0, omega = 0;
  Vec2 du{0, 0};    // displacement fluctuation as written by the app
  Vec2 s{0, 0};     // reduced position in [0,1)
  Int2 im{0, 0};    // periodic image counts: unwrapped reduced position is s + im
  Vec2 s0{0, 0};    // unwrapped reduced position at the start of biaxial loading
  Vec2 su() const { return s + im.cast<double>(); }
};

struct Contact {
  int i = 0, j = 0;  // global ids
  Vec2 xi{0, 0};     // real position of i
  Vec2 l{0, 0};      // branch vector from i to (the nearest image of) j
  double fel = 0, fn = 0, ft = 0;
  bool cohesive = false;
};

struct Snapshot {
  std::string label, stage, dir;
  long step = 0;
  double time = 0;
  Mat2 h = Mat2::Identity(), h_ref = Mat2::Identity();
  Mat2 stress = Mat2::Zero();
  double kn = 0, kt = 0, mu = 0, f0 = 0;
  long bonds_broken = 0;
  std::vector<Particle> p;  // p[gid]
  std::vector<Contact> c;

  int n() const { return int(p.size()); }
  // Engineering strains from h_ref, compression positive (as timeseries.csv).
  double eps11() const { return 1 - h(0, 0) / h_ref(0, 0); }
  double eps22() const { return 1 - h(1, 1) / h_ref(1, 1); }
  double area() const { return std::abs(h.determinant()); }
  double mean_diameter() const;
};

Snapshot read_snapshot(const std::string& dir);  // throws std::runtime_error

// Labels of run_dir/state/*, each holding a meta.toml, ordered by step (then label).
std::vector<std::string> list_states(const std::string& run_dir);

}  // namespace analysis
