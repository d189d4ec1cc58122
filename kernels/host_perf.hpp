// The host-only performance helpers, in one place. None changes a result; each applies
// only where the kernels run on the host (OpenMP, Serial) and compiles to nothing or to
// the plain form for a device:
// - kLoopBlock: the pairs or particles a host kernel iteration handles as one loop (64;
//   1 on a device, where a thread takes one);
// - raw / Raw2 / for_each_component: plain pointers and contiguous loops over a block,
//   so that the host compiler keeps loop invariants in registers and vectorises;
// - DEM_SIMD: a block's loop has independent iterations (vectorise it);
// - DEM_GATHER_FUNCTION / DEM_GATHER_LOOP: loads through index lists stay scalar on x86
//   without AVX-512, where emulated gathers cost more;
// - DEM_PREFETCH: fetch a cache line ahead of use;
// - lane_fold / lane_sum / lane_max: a block's terms summed in a fixed order that
//   vectorises (the sums stay independent of the thread count);
// - detail::SpeedSplit: how block_reduce splits a call's blocks between host threads that
//   run at different speeds on a shared machine.
#pragma once
#include <algorithm>
#include <vector>

#include "types.hpp"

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

// Work items per kernel iteration for the loops that run as blocks: on the host a block of
// pairs or particles is one loop the compiler vectorises (DEM_SIMD); on a GPU one each.
constexpr int kLoopBlock = Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible ? 64 : 1;

// Plain-pointer access to a View1 / View2, for loops the host compiler is to vectorise:
// taken as locals inside a kernel, the data pointers stay in registers.
template <class T> KOKKOS_INLINE_FUNCTION T* raw(const View1<T>& v) { return v.data(); }
template <class T> struct Raw2 {
  T* p;
  int stride;  // between the two components (LayoutLeft); LayoutRight: 1
  KOKKOS_INLINE_FUNCTION T& operator()(int i, int d) const {
    if constexpr (std::is_same<typename View2<T>::array_layout, Kokkos::LayoutRight>::value) return p[2 * i + d];
    else return p[i + stride * d];
  }
};
template <class T> KOKKOS_INLINE_FUNCTION Raw2<T> raw(const View2<T>& v) { return {v.data(), int(v.stride(1))}; }

// f(e, l) for both components d of items i = i0 .. i0 + ni - 1 of View2s laid out like
// View2 and of the same extent (stride: their Raw2::stride): e is the element's offset
// from data(), l = 2 (i - i0) + d.
// For updates that treat the two components alike: with LayoutRight (the host) the block
// is one contiguous loop, with no shuffling of components in and out of SIMD registers.
template <class F>
KOKKOS_INLINE_FUNCTION void for_each_component(int i0, int ni, int stride, F&& f) {
  if constexpr (std::is_same<View2<real>::array_layout, Kokkos::LayoutRight>::value) {
    DEM_SIMD
    for (int l = 0; l < 2 * ni; ++l) f(2 * i0 + l, l);
  } else {
    for (int d = 0; d < 2; ++d)
      for (int q = 0; q < ni; ++q) f(i0 + q + stride * d, 2 * q + d);
  }
}

namespace detail {

// The split of one call site's blocks between the threads. A short call gets a static
// split, one share a thread sized by that thread's blocks per second over the previous
// calls: the vCPUs of a shared machine run at different speeds (for hours, or for a
// while), and a dynamic schedule costs a rendezvous and a handout per chunk, about 5 us a
// call (Kokkos 3.4, OpenMP, 2 threads), 3-5 % of a 22,500-disk pass. A longer call is
// handed out dynamically: the cost is then small, and a thread descheduled during the
// call is helped.
struct SpeedSplit {
  static constexpr double kStaticUpTo = 5e-4;  // s: the last call's time, for a static split
  std::vector<double> rate;     // blocks per second of share t, smoothed; 0: not measured
  std::vector<double> seconds;  // share t's time in the last call
  std::vector<int> bounds;      // share t: blocks bounds[t] .. bounds[t + 1] - 1
  double wall = 0;              // the last call's time

  bool static_split() const { return wall < kStaticUpTo; }
  void plan(int nb, int threads) {
    if (int(rate.size()) != threads) { rate.assign(threads, 0); seconds.assign(threads, 0); }
    // Shares in proportion to the rates, none under a quarter of the fastest one's (a
    // share cut to nothing would never be measured again).
    const double fastest = *std::max_element(rate.begin(), rate.end());
    auto weight = [&](int t) { return fastest > 0 ? std::max(rate[t], fastest / 4) : 1.0; };
    double total = 0;
    for (int t = 0; t < threads; ++t) total += weight(t);
    bounds.assign(threads + 1, nb);
    double acc = 0;
    for (int t = 0; t < threads; ++t) {
      bounds[t] = int(nb * (acc / total) + 0.5);
      acc += weight(t);
    }
  }
  // Each share's rate in this call, limited to a change by a factor 1.5 (a thread
  // descheduled once keeps most of its share), blended into the smoothed one.
  void learn() {
    wall = 0;
    for (size_t t = 0; t < rate.size(); ++t) {
      wall = std::max(wall, seconds[t]);
      const int blocks = bounds[t + 1] - bounds[t];
      if (blocks < 1 || seconds[t] <= 0) continue;
      const double r = blocks / seconds[t];
      rate[t] = rate[t] > 0 ? 0.7 * rate[t] + 0.3 * std::min(1.5 * rate[t], std::max(rate[t] / 1.5, r)) : r;
    }
  }
};

}  // namespace detail

// op folded over 0 and x[0 .. n-1], n <= B, in a fixed order that a host compiler
// vectorises: L interleaved partial results from 0 (x[n .. B-1] are zeroed for it), then
// a fixed tree. Folded one by one, a block's terms make one chain of dependent operations.
template <int B, class Op>
KOKKOS_INLINE_FUNCTION real lane_fold(real* x, int n, Op op) {
  constexpr int L = B % 8 == 0 ? 8 : 1;
  for (int q = n; q < B; ++q) x[q] = 0;
  real l[L] = {};
  for (int g = 0; g < B; g += L)
    for (int q = 0; q < L; ++q) l[q] = op(l[q], x[g + q]);
  if constexpr (L == 8) return op(op(op(l[0], l[1]), op(l[2], l[3])), op(op(l[4], l[5]), op(l[6], l[7])));
  else return l[0];
}
struct Plus {
  KOKKOS_INLINE_FUNCTION real operator()(real a, real b) const { return a + b; }
};
struct Larger {  // NaNs are skipped, as by a running dem::max from 0
  KOKKOS_INLINE_FUNCTION real operator()(real a, real b) const { return dem::max(a, b); }
};
template <int B> KOKKOS_INLINE_FUNCTION real lane_sum(real* x, int n) { return lane_fold<B>(x, n, Plus{}); }
template <int B> KOKKOS_INLINE_FUNCTION real lane_max(real* x, int n) { return lane_fold<B>(x, n, Larger{}); }

}  // namespace dem
