// block_reduce: on the host its sum is the sum in block order, bit for bit, whatever
// split of the blocks between the threads a call gets (the split follows the threads'
// measured speeds, so it moves from call to call); and the split itself: shares in
// proportion to the measured rates, none starved, one slow call damped.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "block_reduce.hpp"

using namespace dem;

namespace {

// Terms whose sum depends on the order of addition (magnitudes 1e-8 .. 1e8).
real term(int i) { return real(std::pow(10.0, (i * 7919) % 17 - 8) * ((i % 3) - 1.0)); }

// Outside the test body: a CUDA extended lambda cannot live in a gtest TestBody.
real block_sum(const View1<real>& x, int n) {
  constexpr int B = kLoopBlock;
  return block_reduce<Sums<1>>("test::block_reduce", (n + B - 1) / B, KOKKOS_LAMBDA(int b, Sums<1>& acc) {
    real s = 0;
    for (int i = b * B; i < dem::min(n, b * B + B); ++i) s += x(i);
    acc.v[0] += s;
  }).v[0];
}

TEST(BlockReduce, SumInBlockOrderWhateverTheSplit) {
  constexpr int B = kLoopBlock;
  const int n = 100 * B + 17, nb = (n + B - 1) / B;
  View1<real> x("x", n);
  auto h = Kokkos::create_mirror_view(x);
  for (int i = 0; i < n; ++i) h(i) = term(i);
  Kokkos::deep_copy(x, h);
  // The reference: each block's terms in order from zero, then the blocks in order.
  real ref = 0, magnitude = 0;
  for (int b = 0; b < nb; ++b) {
    real s = 0;
    for (int i = b * B; i < std::min(n, b * B + B); ++i) { s += h(i); magnitude += std::abs(h(i)); }
    ref += s;
  }
  constexpr bool host = Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible;
  for (int call = 0; call < 200; ++call) {  // the split is learned and moves over the calls
    const real got = block_sum(x, n);
    if (host) ASSERT_EQ(got, ref) << "call " << call;
    else ASSERT_NEAR(got, ref, 1e-6 * magnitude) << "call " << call;  // a device's own reduction order
  }
}

TEST(SpeedSplit, SharesFollowRates) {
  detail::SpeedSplit s;
  s.plan(300, 2);  // nothing measured: even shares
  EXPECT_EQ(s.bounds, (std::vector<int>{0, 150, 300}));
  s.rate = {2e6, 1e6};
  s.plan(300, 2);
  EXPECT_EQ(s.bounds, (std::vector<int>{0, 200, 300}));
  s.rate = {1e6, 0};  // a share never measured (or very slow) keeps a quarter's weight
  s.plan(500, 2);
  EXPECT_EQ(s.bounds, (std::vector<int>{0, 400, 500}));
}

TEST(SpeedSplit, LearnsRatesAndDampsOneSlowCall) {
  detail::SpeedSplit s;
  s.plan(300, 2);
  s.seconds = {150e-6, 300e-6};  // first measurement: taken as it is
  s.learn();
  EXPECT_DOUBLE_EQ(s.rate[0], 1e6);
  EXPECT_DOUBLE_EQ(s.rate[1], 0.5e6);
  EXPECT_DOUBLE_EQ(s.wall, 300e-6);
  EXPECT_TRUE(s.static_split());
  s.plan(300, 2);
  EXPECT_EQ(s.bounds, (std::vector<int>{0, 200, 300}));
  // Share 0 descheduled for 10 ms: its measured rate counts as 1/1.5 of the smoothed one.
  s.seconds = {10e-3, 200e-6};
  s.learn();
  EXPECT_DOUBLE_EQ(s.rate[0], 0.7e6 + 0.3e6 / 1.5);
  EXPECT_DOUBLE_EQ(s.rate[1], 0.5e6);
  EXPECT_FALSE(s.static_split());  // a call over kStaticUpTo: the next one is dynamic
}

}  // namespace
