// Contact fabric and particle sizes. Fabric tensor Phi = <n n> over the contact
// normals; with the orientation density E(t) = (1/pi)(1 + a cos 2(t - t_a)) on
// [0, pi), a = 2 (phi_1 - phi_2) (phi_1 >= phi_2 its eigenvalues) and t_a the major
// direction. Angles are to the horizontal axis 2, as in the figures.
#pragma once

#include <vector>

#include "snapshot.hpp"

namespace analysis {

struct Fabric {
  Mat2 phi = Mat2::Zero();
  double anisotropy = 0;      // 2 (phi_1 - phi_2)
  double major_angle_deg = 0; // of the major eigenvector, to the horizontal, [0, 180)
  int contacts = 0;
};

Fabric fabric_of(const std::vector<Vec2>& normals);
std::vector<Vec2> contact_normals(const Snapshot& sn);

// Orientation density over [0, 180) degrees (nbins equal bins), in 1/rad, integral 1 over [0, pi).
std::vector<double> orientation_density(const std::vector<Vec2>& normals, int nbins);

struct SizeStats {
  double d_min = 0, d_max = 0, d_mean = 0, d_std = 0;
  std::vector<double> edges, count;  // histogram of diameters
};

SizeStats size_stats(const std::vector<double>& diameters, int nbins);

}  // namespace analysis
