// 2x2 geometry of the periodic cell: Eigen types, minimum image, wrapping, angles.
// Real position r = h s, h's columns are the cell vectors, s reduced in [0,1)^2.
// Axis 1 (index 0, x) is axial, drawn vertical; axis 2 (index 1, y) lateral, horizontal.
#pragma once

#include <cmath>

#include <Eigen/Dense>

namespace analysis {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Int2 = Eigen::Vector2i;

constexpr double kPi = 3.14159265358979323846;

inline double wrap01(double x) {
  x -= std::floor(x);
  return x >= 1.0 ? 0.0 : x;
}
inline Vec2 wrap01(const Vec2& s) { return {wrap01(s.x()), wrap01(s.y())}; }

// Integer shift k such that ds + k lies in [-1/2, 1/2]^2.
inline Int2 image_shift(const Vec2& ds) {
  return {-int(std::lround(ds.x())), -int(std::lround(ds.y()))};
}
inline Vec2 min_image(const Vec2& ds) { return ds + image_shift(ds).cast<double>(); }

// Angle of a real direction to the horizontal axis 2, in degrees, folded into [0, 180).
inline double angle_to_horizontal_deg(const Vec2& a) {
  double t = std::atan2(a.x(), a.y()) * 180.0 / kPi;
  t = std::fmod(t, 180.0);
  if (t < 0) t += 180.0;
  return t >= 180.0 ? 0.0 : t;
}

// Unit direction (x1, x2) at angle t (degrees) to the horizontal.
inline Vec2 direction_deg(double t) {
  const double a = t * kPi / 180.0;
  return {std::sin(a), std::cos(a)};
}

// Distance between two orientations (mod 180 degrees), in [0, 90].
inline double angle_distance_deg(double a, double b) {
  double d = std::fmod(std::abs(a - b), 180.0);
  return d > 90.0 ? 180.0 - d : d;
}

// Matrix from the row-major list [xx, xy, yx, yy] of meta.toml.
inline Mat2 mat_from_rowmajor(const double v[4]) {
  Mat2 m;
  m << v[0], v[1], v[2], v[3];
  return m;
}

}  // namespace analysis
