// Sample generation: disk sizes from a distribution, placed on the paper's grid or at
// random without overlap, in a rectangular periodic cell. Host-only and Kokkos-free:
// the caller copies the result into dem::Particles.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace protocol {

struct SizeDistribution {
  enum class Kind { UniformRadius, UniformArea, Bidisperse, Lognormal, Table };
  Kind kind = Kind::UniformRadius;
  double r_ratio = 5.0 / 3.0;     // UniformRadius, UniformArea: r_max / r_min
  double size_ratio = 1.4;        // Bidisperse: d_large / d_small
  double large_fraction = 0.5;    // Bidisperse: number fraction of large disks
  double sigma_ln = 0.25;         // Lognormal: standard deviation of ln d
  double max_ratio = 10;          // Lognormal: truncated to d_max / d_min <= this (symmetric in ln d)
  // Table: diameters (any unit, increasing) and the cumulative fraction at each (from 0 to 1),
  // by number or by mass (area, in 2D; converted to by number by exact integration).
  std::vector<double> table_d, table_cum;
  bool table_by_mass = false;
};

struct SampleSpec {
  int n = 2500;
  uint64_t seed = 1;              // one mt19937_64: the sizes first, then (Random) the positions
  SizeDistribution sizes;
  double mean_diameter = 1;       // the radii are scaled to this number-mean diameter exactly
  enum class Placement { Grid, Random };
  Placement placement = Placement::Grid;
  double grid_spacing = 1.1;      // Grid: pitch in units of the largest diameter
  double solid_fraction = 0.3;    // Random: solid area / cell area of the square cell
  // Refuse a sample whose cell, compressed to solid fraction 0.9, is narrower than two
  // neighbour cutoffs, 2 (d_max + skin): the periodic minimum image needs that.
  double skin = 0;                // a length, like mean_diameter (a scene's skin times its mean_diameter)
};

struct Sample {
  std::vector<double> radius;     // by particle (gid order = drawing order, also when placed at random)
  std::vector<double> sx, sy;     // reduced positions in [0, 1)
  double h[4] = {0, 0, 0, 0};     // cell matrix xx, xy, yx, yy (columns = cell vectors)
};

// Throws std::invalid_argument with a message that names the offending SampleSpec field.
Sample generate_sample(const SampleSpec& spec);

}  // namespace protocol
