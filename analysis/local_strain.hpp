// Local strain of each particle between a reference and a current configuration:
// the best-fit deformation gradient F_i over its neighbour pairs (least squares on
// the branch vectors, l_ij ~ F_i l0_ij, pairs found in the reference configuration
// and followed by their image shift), then, compression positive as the macroscopic
// strains, eps_i = I - sym(F_i), its deviatoric second invariant
// eps_q = sqrt((e11 - e22)^2 / 4 + e12^2), the volumetric part e11 + e22 and the
// non-affine residual D2min = (1/n) sum |l - F l0|^2 (Falk and Langer). docs/analysis.md.
#pragma once

#include <vector>

#include "pairs.hpp"

namespace analysis {

struct StrainTensor {
  double e11 = 0, e22 = 0, e12 = 0;
  double q() const;  // sqrt((e11 - e22)^2 / 4 + e12^2)
  double v() const { return e11 + e22; }
};

// Compression-positive small strain of a deformation gradient: I - sym(F).
StrainTensor strain_of(const Mat2& F);

struct LocalStrain {
  std::vector<Mat2> F;
  std::vector<StrainTensor> eps;
  std::vector<double> d2min;
  std::vector<int> neighbours;
  std::vector<char> valid;  // at least two neighbours spanning the plane
  std::vector<double> eps_q() const;  // NaN where not valid
};

LocalStrain local_strain(const Config& ref, const Config& cur, const std::vector<Pair>& pairs);

}  // namespace analysis
