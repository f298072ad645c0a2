// The shared text helpers: trim's character set and parse_finite's whole-string, finite-only rule.
#include <gtest/gtest.h>

#include "core/text.hpp"

TEST(CoreText, TrimRemovesOnlyTheGivenCharactersAtTheEnds) {
  EXPECT_EQ(wh::trim("  a b\t\r"), "a b");
  EXPECT_EQ(wh::trim(" \t\r "), "");
  EXPECT_EQ(wh::trim(""), "");
  EXPECT_EQ(wh::trim(" x\r", " \t"), "x\r");
}

TEST(CoreText, ParseFiniteTakesWholeFiniteNumbersOnly) {
  double v = 0;
  EXPECT_TRUE(wh::parse_finite("0.25", v));
  EXPECT_EQ(v, 0.25);
  EXPECT_TRUE(wh::parse_finite("-1e3", v));
  EXPECT_EQ(v, -1000.0);
  for (const char* bad : {"", "1.5m", "abc", "inf", "nan", "1e999", "1 "}) EXPECT_FALSE(wh::parse_finite(bad, v)) << bad;
}
