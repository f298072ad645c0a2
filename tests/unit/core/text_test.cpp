// The shared text helpers: trim's character set, parse_finite's whole-string, finite-only rule and shown's cut.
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

TEST(CoreText, ShownCutsLongValuesToEightyCharactersAndAnEllipsis) {
  EXPECT_EQ(wh::shown("1e308,0"), "1e308,0");
  const std::string edge(wh::kShownChars, 'x');
  EXPECT_EQ(wh::shown(edge), edge);
  EXPECT_EQ(wh::shown(std::string(100000, '7')), std::string(80, '7') + "... (100000 bytes)");
  // A two-byte character across the cut is left out whole, not halved.
  const std::string accents = std::string(79, 'a') + "\xc3\xa9" + std::string(10, 'b');
  EXPECT_EQ(wh::shown(accents), std::string(79, 'a') + "... (91 bytes)");
}
