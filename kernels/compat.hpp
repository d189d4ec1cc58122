// Small shims so the kernels compile against Kokkos 3.4 and 4.x alike.
// 3.4 keeps math in Kokkos::Experimental and has no min/max for device code.
#pragma once
#include <Kokkos_Core.hpp>

#if KOKKOS_VERSION >= 40000
#define DEM_KMATH Kokkos
#else
#define DEM_KMATH Kokkos::Experimental
#endif

// DEM_SIMD before a loop tells the host compiler that its iterations are independent, so
// that it may vectorise it (GCC ivdep; clang assume_safety). Nothing in device code.
// Not OpenMP's simd: GCC turns the loop's struct temporaries into per-lane arrays there
// and then gives up.
#if defined(__CUDA_ARCH__) || defined(__HIP_DEVICE_COMPILE__)
#define DEM_SIMD
#elif defined(__clang__)
#define DEM_SIMD _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define DEM_SIMD _Pragma("GCC ivdep")
#else
#define DEM_SIMD
#endif

// DEM_GATHER_FUNCTION before a function whose loop loads through index lists (gathers), and
// DEM_GATHER_LOOP before that loop: on x86 hosts without AVX-512 the loop stays scalar,
// because emulated SIMD gathers (a load and an insert per lane) cost more than scalar
// loads there (the pair kernel's inputs: 12 % of the kernel on Zen 3, AVX2). Elsewhere,
// and in GPU builds, an inline function with a DEM_SIMD loop.
#if defined(__x86_64__) && !defined(__AVX512F__) && !defined(KOKKOS_ENABLE_CUDA) && !defined(KOKKOS_ENABLE_HIP)
#define DEM_SCALAR_GATHERS 1
#else
#define DEM_SCALAR_GATHERS 0
#endif
#if DEM_SCALAR_GATHERS && defined(__clang__)
#define DEM_GATHER_FUNCTION KOKKOS_INLINE_FUNCTION
#define DEM_GATHER_LOOP _Pragma("clang loop vectorize(disable)")
#elif DEM_SCALAR_GATHERS && defined(__GNUC__)  // GCC before 14 has no loop pragma for it
#define DEM_GATHER_FUNCTION __attribute__((noinline, optimize("no-tree-vectorize")))
#define DEM_GATHER_LOOP
#else
#define DEM_GATHER_FUNCTION KOKKOS_INLINE_FUNCTION
#define DEM_GATHER_LOOP DEM_SIMD
#endif

// DEM_PREFETCH(p): ask the host cache to fetch the line of p (no effect on results).
#if defined(__CUDA_ARCH__) || defined(__HIP_DEVICE_COMPILE__) || !(defined(__GNUC__) || defined(__clang__))
#define DEM_PREFETCH(p)
#else
#define DEM_PREFETCH(p) __builtin_prefetch(p)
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
