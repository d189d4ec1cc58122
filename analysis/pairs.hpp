// A configuration of the periodic assembly (cell and unwrapped reduced positions, by
// global id) and the neighbour pairs of one configuration, each with the image shift
// that makes it a minimum-image pair there. Following a pair by its shift k through
// another configuration (branch h (su_j + k - su_i)) tracks the same two material
// points even when they cross the boundary in between.
#pragma once

#include <vector>

#include "snapshot.hpp"

namespace analysis {

struct Config {
  Mat2 h = Mat2::Identity();
  std::vector<Vec2> su;  // unwrapped reduced positions, by global id
  Vec2 branch(int i, int j, const Int2& k) const { return h * (su[size_t(j)] + k.cast<double>() - su[size_t(i)]); }
};

Config current_config(const Snapshot& sn);    // h, s + im
Config reference_config(const Snapshot& sn);  // h_ref, s0 (start of biaxial loading)

struct Pair {
  int i = 0, j = 0;  // i < j
  Int2 k{0, 0};      // image shift of j
};

// Pairs whose centre distance in cfg is below r_i + r_j + gap (cell list in reduced
// space; brute force for cells narrower than three cutoffs).
std::vector<Pair> find_pairs(const Config& cfg, const std::vector<double>& radius, double gap);

// Image shift of pair (i, j) that makes it a minimum-image pair in cfg.
Int2 pair_shift(const Config& cfg, int i, int j);

}  // namespace analysis
