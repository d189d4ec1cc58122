// Constructed assemblies for the analysis tests: disks on a jittered grid in a
// reference cell, moved by an affine cell deformation plus a prescribed displacement
// field, with the periodic bookkeeping (s in [0,1), image counts, s0) of the app. A
// state folder of such an assembly is written by the app's own writer
// (test_app_snapshot.cpp), never by a writer of the tests.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "directions.hpp"
#include "snapshot.hpp"

namespace analysis {
namespace test {

// Disks on an nx x ny grid filling h_ref, jittered by `jitter` (fraction of the pitch),
// radii uniform in [0.375, 0.625] (mean diameter 1), a random initial image count each.
inline Snapshot grid_assembly(const Mat2& h_ref, int nx, int ny, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), R(0.375, 0.625);
  std::uniform_int_distribution<int> I(-3, 3);
  Snapshot sn;
  sn.label = "constructed";
  sn.stage = "biaxial";
  sn.h = sn.h_ref = h_ref;
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b) {
      Particle p;
      p.gid = int(sn.p.size());
      p.r = R(rng);
      const Vec2 s((a + 0.5 + jitter * U(rng)) / nx, (b + 0.5 + jitter * U(rng)) / ny);
      p.s = wrap01(s);
      p.im = {I(rng), I(rng)};
      p.s0 = p.s + p.im.cast<double>();
      p.x = h_ref * p.s;
      sn.p.push_back(p);
    }
  return sn;
}

// Moves every particle from its reference position r0 = h_ref s0 to
// h h_ref^-1 r0 + u(r0) (u in real space), with the cell now h; keeps s, im, x, du consistent.
inline void deform(Snapshot& sn, const Mat2& h, const std::function<Vec2(const Vec2&)>& u) {
  sn.h = h;
  const Mat2 F = h * sn.h_ref.inverse(), hi = h.inverse();
  for (auto& p : sn.p) {
    const Vec2 r0 = sn.h_ref * p.s0;
    const Vec2 su = hi * (F * r0 + u(r0));
    p.im = {int(std::floor(su.x())), int(std::floor(su.y()))};
    p.s = wrap01(su - p.im.cast<double>());
    p.im = (su - p.s).array().round().cast<int>();
    p.x = h * p.s;
    p.du = h * (p.s + p.im.cast<double>() - p.s0);
  }
}

// Slip in bands along an admissible direction dir of the reference cell: across each
// band [start, start + width] (w = n . r0, start + width <= period) the material shears
// by gamma along the band; outside it does not deform. The slip accumulated over a
// period shears the cell: h = F (h_ref + gamma n_bands width t (q, -p)), t = a / |a|,
// which keeps the band's lattice vector h (p, q) = F h_ref (p, q).
struct Slip {
  Direction dir;
  std::vector<double> starts;
  double width = 1, gamma = 0;
  Vec2 displacement(const Vec2& r0) const {
    const double w = dir.normal.dot(r0), k = std::floor(w / dir.period), x = w - k * dir.period;
    double g = k * width * double(starts.size());
    for (double s : starts) g += std::min(std::max(x - s, 0.0), width);
    return gamma * g * dir.a.normalized();
  }
  Mat2 cell_change() const {
    return gamma * double(starts.size()) * width * dir.a.normalized() * Eigen::RowVector2d(dir.q, -dir.p);
  }
};

// Moves the particles by the slips, then the homogeneous strain F (r -> F (r0 + u)),
// plus an optional non-affine noise per particle.
inline void apply_slips(Snapshot& sn, const std::vector<Slip>& slips, const Mat2& F, double noise = 0,
                        unsigned seed = 0) {
  Mat2 h = sn.h_ref;
  for (const auto& sl : slips) h += sl.cell_change();
  std::mt19937 rng(seed);
  std::normal_distribution<double> G(0, 1);
  deform(sn, F * h, [&](const Vec2& r0_cell) {
    // deform() maps r0 with F h h_ref^-1; undo that to get back to a pure displacement.
    const Mat2 Fc = F * h * sn.h_ref.inverse();
    Vec2 u(0, 0);
    for (const auto& sl : slips) u += sl.displacement(r0_cell);
    const Vec2 target = F * (r0_cell + u) + noise * Vec2(G(rng), G(rng));
    return Vec2(target - Fc * r0_cell);
  });
}

}  // namespace test
}  // namespace analysis
