// Sums whose value does not depend on the thread count or the backend's schedule.
// On the host, the range is cut into blocks of kLoopBlock, the blocks are split between
// the threads (SpeedSplit), and each block's partial sum is kept and added in block
// order. On a device: Kokkos's parallel_reduce.
#pragma once
#include <chrono>
#include <vector>

#include "host_perf.hpp"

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
    auto one = [=](int blk) {
      T acc{};
      f(blk, acc);
      part[blk] = acc;
    };
    using clock = std::chrono::steady_clock;
    const int threads = ExecSpace().concurrency();
    thread_local detail::SpeedSplit split;  // one per call site: F is the caller's lambda
    if (threads == 1) {
      Kokkos::parallel_for(name, Kokkos::RangePolicy<ExecSpace>(0, nb), one);
    } else if (split.static_split()) {
      split.plan(nb, threads);
      const int* bounds = split.bounds.data();
      double* seconds = split.seconds.data();
      Kokkos::parallel_for(name, Kokkos::RangePolicy<ExecSpace>(0, threads, Kokkos::ChunkSize(1)), [=](int t) {
        const auto t0 = clock::now();
        for (int blk = bounds[t]; blk < bounds[t + 1]; ++blk) one(blk);
        seconds[t] = std::chrono::duration<double>(clock::now() - t0).count();
      });
      split.learn();
    } else {
      // About 32 chunks a thread: handing out a chunk costs about 45 ns (Kokkos 3.4's
      // OpenMP backend), and the last chunk is the most a thread can be left waiting for.
      const auto t0 = clock::now();
      const int chunk = std::max(4, nb / (32 * threads));
      Kokkos::parallel_for(name, Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>(0, nb, Kokkos::ChunkSize(chunk)), one);
      split.wall = std::chrono::duration<double>(clock::now() - t0).count();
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
