// Small shims so the kernels compile against Kokkos 3.4 and 4.x alike.
// 3.4 keeps math in Kokkos::Experimental and has no min/max for device code.
// The host performance helpers (SIMD, gathers, prefetch): host_perf.hpp.
#pragma once
#include <Kokkos_Core.hpp>

// The kernels are lambdas: on CUDA they need device lambdas (an option before Kokkos 4).
#if defined(KOKKOS_ENABLE_CUDA) && KOKKOS_VERSION < 40000 && !defined(KOKKOS_ENABLE_CUDA_LAMBDA)
#error "this Kokkos has CUDA without device lambdas: rebuild it with Kokkos_ENABLE_CUDA_LAMBDA=ON"
#endif

#if KOKKOS_VERSION >= 40000
#define DEM_KMATH Kokkos
#else
#define DEM_KMATH Kokkos::Experimental
#endif

namespace dem {

template <class T> KOKKOS_INLINE_FUNCTION T sqrt(T x) { return DEM_KMATH::sqrt(x); }
template <class T> KOKKOS_INLINE_FUNCTION T floor(T x) { return DEM_KMATH::floor(x); }
template <class T> KOKKOS_INLINE_FUNCTION T abs(T x) { return x < T(0) ? -x : x; }
template <class T> KOKKOS_INLINE_FUNCTION T min(T a, T b) { return b < a ? b : a; }
template <class T> KOKKOS_INLINE_FUNCTION T max(T a, T b) { return a < b ? b : a; }
template <class T> KOKKOS_INLINE_FUNCTION bool isfinite(T x) { return DEM_KMATH::isfinite(x); }
// Nearest integer, half away from zero is not needed: any consistent rounding works for
// the minimum image as long as |x| < 1/2 for pairs within the cutoff.
template <class T> KOKKOS_INLINE_FUNCTION T nearest(T x) { return floor(x + T(0.5)); }

}  // namespace dem
