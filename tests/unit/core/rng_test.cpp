// The seeded generator: its stream is part of every output's bytes, so it is pinned to the published
// xoshiro256** (seeded through splitmix64) and its helpers to their ranges.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"

using wh::Rng;

TEST(CoreRng, StreamIsXoshiro256StarStarSeededBySplitmix64) {
  Rng zero(0);
  EXPECT_EQ(zero.next_u64(), 0x99ec5f36cb75f2b4ull);
  EXPECT_EQ(zero.next_u64(), 0xbf6e1f784956452aull);
  EXPECT_EQ(zero.next_u64(), 0x1a5f849d4933e6e0ull);
  Rng one(1);
  EXPECT_EQ(one.next_u64(), 0xb3f2af6d0fc710c5ull);
  EXPECT_EQ(one.next_u64(), 0x853b559647364ceaull);
}

TEST(CoreRng, StateRoundTripsAndReseedRestarts) {
  Rng a(42);
  for (int i = 0; i < 10; ++i) a.next_u64();
  Rng b(7);
  b.set_state(a.state());
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
  a.reseed(42);
  Rng fresh(42);
  EXPECT_EQ(a.next_u64(), fresh.next_u64());
}

TEST(CoreRng, HelpersStayInTheirRanges) {
  Rng r(3);
  double sum = 0, sum2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double v = r.uniform(-2.0, 5.0);
    ASSERT_GE(v, -2.0);
    ASSERT_LT(v, 5.0);
    ASSERT_LT(r.below(7), 7u);
    const double g = r.normal();
    ASSERT_TRUE(std::isfinite(g));
    sum += g;
    sum2 += g * g;
  }
  EXPECT_EQ(r.below(0), 0u);
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
}

TEST(CoreRng, SplitGivesIndependentReproducibleStreams) {
  Rng a(9), b(9);
  Rng a1 = a.split(1), b1 = b.split(1);
  EXPECT_EQ(a1.next_u64(), b1.next_u64());
  Rng c(9);
  Rng c2 = c.split(2);
  Rng d(9);
  Rng d1 = d.split(1);
  EXPECT_NE(c2.next_u64(), d1.next_u64());
}
