// Bit-for-bit comparison of two simulations' dynamic state (for tests that run one
// system two ways: continued from a checkpoint, fused against single steps).
#pragma once
#include <gtest/gtest.h>

#include "helpers.hpp"

namespace dem {
namespace test {

inline void expect_same_state(const Simulation& a, const Simulation& b) {
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.nl.builds, b.nl.builds);
  EXPECT_EQ(a.bonds_broken, b.bonds_broken);
  EXPECT_EQ(host(a.p.s), host(b.p.s));
  EXPECT_EQ(host(a.p.v), host(b.p.v));
  EXPECT_EQ(host(a.p.a), host(b.p.a));
  EXPECT_EQ(host(a.p.b), host(b.p.b));
  EXPECT_EQ(host(a.p.theta), host(b.p.theta));
  EXPECT_EQ(host(a.p.omega), host(b.p.omega));
  EXPECT_EQ(host(a.p.force), host(b.p.force));
  EXPECT_EQ(host(a.p.torque), host(b.p.torque));
  EXPECT_EQ(host(a.nl.ft), host(b.nl.ft));
  const Mat2 sa = a.last.stress(), sb = b.last.stress();
  EXPECT_EQ(sa.xx, sb.xx); EXPECT_EQ(sa.xy, sb.xy); EXPECT_EQ(sa.yy, sb.yy);
  EXPECT_EQ(a.cell.h.xx, b.cell.h.xx); EXPECT_EQ(a.cell.h.yy, b.cell.h.yy);
}

}  // namespace test
}  // namespace dem
