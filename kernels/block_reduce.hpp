// Sums whose value does not depend on the thread count or the backend's schedule.
// On the host, the range is cut into blocks of kLoopBlock, blocks are handed out
// dynamically (a core slowed by another tenant takes fewer of them), and each block's
// partial sum is kept and added in block order. On a device: Kokkos's parallel_reduce.
#pragma once
#include <algorithm>
#include <vector>

#include "types.hpp"

namespace dem {

// Sum over blocks 0 .. nb-1 of f(blk, acc), which adds block blk's terms to acc (T: zero
// when value-initialised, operator+=).
template <class T, class F>
T block_reduce(const char* name, int nb, const F& f) {
  T total{};
  if constexpr (Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible) {
    thread_local std::vector<T> partials;  // kept between calls: no allocation per step
    if (int(partials.size()) < nb) partials.resize(nb);
    T* part = partials.data();
    auto one = KOKKOS_LAMBDA(int blk) {
      T acc{};
      f(blk, acc);
      part[blk] = acc;
    };
    const int threads = ExecSpace().concurrency();
    if (threads == 1) {  // the static schedule (no work-sharing cost); the result is the same
      Kokkos::parallel_for(name, Kokkos::RangePolicy<ExecSpace>(0, nb), one);
    } else {
      // About 32 chunks a thread: handing out a chunk costs about 45 ns (Kokkos 3.4's
      // OpenMP backend), and the last chunk is the most a thread can be left waiting for.
      const int chunk = std::max(4, nb / (32 * threads));
      Kokkos::parallel_for(name, Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>(0, nb, Kokkos::ChunkSize(chunk)), one);
    }
    Kokkos::fence();
    for (int b = 0; b < nb; ++b) total += part[b];
  } else {
    Kokkos::parallel_reduce(name, Kokkos::RangePolicy<ExecSpace>(0, nb), f, total);
  }
  return total;
}

// Sum over i = 0 .. n-1 of f(i, acc), with block_reduce's guarantee.
template <class T, class F>
T ordered_sum(const char* name, int n, const F& f) {
  constexpr int B = kLoopBlock;
  return block_reduce<T>(name, (n + B - 1) / B, KOKKOS_LAMBDA(int blk, T& acc) {
    const int end = dem::min(n, blk * B + B);
    for (int i = blk * B; i < end; ++i) f(i, acc);
  });
}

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

// N sums at once, for ordered_sum.
template <int N>
struct Sums {
  real v[N] = {};
  KOKKOS_INLINE_FUNCTION Sums& operator+=(const Sums& o) {
    for (int k = 0; k < N; ++k) v[k] += o.v[k];
    return *this;
  }
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile Sums& o) volatile {
    for (int k = 0; k < N; ++k) v[k] += o.v[k];
  }
};

}  // namespace dem
