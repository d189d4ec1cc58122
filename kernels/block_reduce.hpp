// Sums whose value does not depend on the thread count or the backend's schedule.
// On the host, the range is cut into blocks of kLoopBlock, the blocks are split between
// the threads (SpeedSplit), and each block's partial sum is kept and added in block
// order. On a device: Kokkos's parallel_reduce.
#pragma once
#include <algorithm>
#include <chrono>
#include <vector>

#include "types.hpp"

namespace dem {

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
