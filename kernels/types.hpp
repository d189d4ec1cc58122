// Scalar type, 2-vectors and 2x2 matrices used on host and device.
#pragma once
#include "compat.hpp"

namespace dem {

#ifdef DEM_USE_FLOAT
using real = float;
#else
using real = double;
#endif
// The contact law's arithmetic and the pair values it writes (forces, springs): float in
// the mixed build (DEM_REAL=mixed), where positions, cell, geometry and sums stay double.
#ifdef DEM_MIXED
using creal = float;
#else
using creal = real;
#endif

using ExecSpace = Kokkos::DefaultExecutionSpace;
using MemSpace = ExecSpace::memory_space;

template <class T> using View1 = Kokkos::View<T*, MemSpace>;
template <class T> using View2 = Kokkos::View<T* [2], MemSpace>;

template <class T> struct Vec2T {
  T x = 0, y = 0;
};
using Vec2 = Vec2T<real>;
using Vec2c = Vec2T<creal>;
template <class T> struct Id { using type = T; };  // keeps a scalar argument out of deduction
template <class T> KOKKOS_INLINE_FUNCTION Vec2T<T> operator+(Vec2T<T> a, Vec2T<T> b) { return {a.x + b.x, a.y + b.y}; }
template <class T> KOKKOS_INLINE_FUNCTION Vec2T<T> operator-(Vec2T<T> a, Vec2T<T> b) { return {a.x - b.x, a.y - b.y}; }
template <class T> KOKKOS_INLINE_FUNCTION Vec2T<T> operator*(typename Id<T>::type c, Vec2T<T> a) { return {c * a.x, c * a.y}; }
template <class T> KOKKOS_INLINE_FUNCTION T dot(Vec2T<T> a, Vec2T<T> b) { return a.x * b.x + a.y * b.y; }
template <class T> KOKKOS_INLINE_FUNCTION T norm(Vec2T<T> a) { return sqrt(dot(a, a)); }
template <class T, class U> KOKKOS_INLINE_FUNCTION Vec2T<T> to(Vec2T<U> a) { return {T(a.x), T(a.y)}; }
// Counter-clockwise quarter turn: the contact tangent is t = perp(n).
template <class T> KOKKOS_INLINE_FUNCTION Vec2T<T> perp(Vec2T<T> a) { return {-a.y, a.x}; }

// Row-major 2x2: m(r,c) with xy = row 0, column 1. Columns of the cell matrix are the
// cell vectors u, v.
struct Mat2 {
  real xx = 0, xy = 0, yx = 0, yy = 0;
  KOKKOS_INLINE_FUNCTION real det() const { return xx * yy - xy * yx; }
  KOKKOS_INLINE_FUNCTION Mat2 inverse() const {
    const real id = real(1) / det();
    return {yy * id, -xy * id, -yx * id, xx * id};
  }
  KOKKOS_INLINE_FUNCTION Mat2 transpose() const { return {xx, yx, xy, yy}; }
};
KOKKOS_INLINE_FUNCTION Vec2 operator*(const Mat2& m, Vec2 a) {
  return {m.xx * a.x + m.xy * a.y, m.yx * a.x + m.yy * a.y};
}
KOKKOS_INLINE_FUNCTION Mat2 operator*(const Mat2& a, const Mat2& b) {
  return {a.xx * b.xx + a.xy * b.yx, a.xx * b.xy + a.xy * b.yy,
          a.yx * b.xx + a.yy * b.yx, a.yx * b.xy + a.yy * b.yy};
}
KOKKOS_INLINE_FUNCTION Mat2 operator+(const Mat2& a, const Mat2& b) {
  return {a.xx + b.xx, a.xy + b.xy, a.yx + b.yx, a.yy + b.yy};
}
KOKKOS_INLINE_FUNCTION Mat2 operator-(const Mat2& a, const Mat2& b) {
  return {a.xx - b.xx, a.xy - b.xy, a.yx - b.yx, a.yy - b.yy};
}
KOKKOS_INLINE_FUNCTION Mat2 operator*(real c, const Mat2& a) {
  return {c * a.xx, c * a.xy, c * a.yx, c * a.yy};
}

// Minimum image in reduced coordinates (SPEC: ds = s_j - s_i - round(s_j - s_i)).
KOKKOS_INLINE_FUNCTION Vec2 min_image(Vec2 ds) {
  return {ds.x - nearest(ds.x), ds.y - nearest(ds.y)};
}
// Squared real length h ds of the minimum-image reduced displacement from s0 to s.
KOKKOS_INLINE_FUNCTION real displacement2(const Mat2& h, Vec2 s, Vec2 s0) {
  const Vec2 u = h * min_image(s - s0);
  return dot(u, u);
}

// Reduction value type for symmetric/general 2x2 sums (Kokkos needs +=, and volatile
// overloads for 3.4).
struct Sum2x2 {
  real m[4] = {0, 0, 0, 0};
  KOKKOS_INLINE_FUNCTION Sum2x2& operator+=(const Sum2x2& o) {
    for (int k = 0; k < 4; ++k) m[k] += o.m[k];
    return *this;
  }
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile Sum2x2& o) volatile {
    for (int k = 0; k < 4; ++k) m[k] += o.m[k];
  }
};

}  // namespace dem
