// Periodic cell h (columns = cell vectors) with per-component strain or stress control.
// Stress-controlled components follow m_h hddot = A (Sigma - sigma_ext) h^-T - eta hdot
// (Parrinello-Rahman type, compression positive); strain-controlled components move at
// a prescribed rate hdot. Host-side state: four numbers, passed by value to kernels.
#pragma once
#include "types.hpp"

namespace dem {

enum class Control { Strain, Stress };

struct Cell {
  Mat2 h, hd, hdd, hddd;            // h and its time derivatives (Gear)
  Control mode[4] = {Control::Strain, Control::Strain, Control::Strain, Control::Strain};
  Mat2 rate;                         // prescribed hdot of strain-controlled components
  Mat2 sigma_ext;                    // target stress of stress-controlled components
  real mass = 1;                     // m_h
  real damping = 0;                  // eta, viscous cell damping
  real max_strain_rate = 0;          // if > 0: |hdot| <= max_strain_rate |h_diag| (loose samples)

  real area() const { return h.det(); }
  bool stress_controlled(int k) const { return mode[k] == Control::Stress; }
  // Strain-controlled components get hd = rate; their hdd, hddd are zero.
  void apply_rates();
  // Cell acceleration from the measured stress (stress-controlled components only).
  Mat2 acceleration(const Mat2& stress) const;
  // Perpendicular widths of the cell (distance between opposite edges).
  Vec2 widths() const;
};

inline real& comp(Mat2& m, int k) { return k == 0 ? m.xx : k == 1 ? m.xy : k == 2 ? m.yx : m.yy; }
inline real comp(const Mat2& m, int k) { return k == 0 ? m.xx : k == 1 ? m.xy : k == 2 ? m.yx : m.yy; }

}  // namespace dem
