// The shared text helpers: trim's character set, split_list's fields, parse_finite's whole-string, finite-only rule,
// utf8_error's well-formed UTF-8, shown's cut and number_text's %g, at six digits and at digits that read back exactly.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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

TEST(CoreText, SplitListKeepsEveryFieldAsWritten) {
  using V = std::vector<std::string>;
  EXPECT_EQ(wh::split_list("flat,stairs-up"), (V{"flat", "stairs-up"}));
  EXPECT_EQ(wh::split_list(""), (V{""}));
  EXPECT_EQ(wh::split_list("a,"), (V{"a", ""}));
  EXPECT_EQ(wh::split_list(",a,,b"), (V{"", "a", "", "b"}));
  EXPECT_EQ(wh::split_list(" a , b"), (V{" a ", " b"}));
  EXPECT_EQ(wh::split_list("/opt/a::/opt/b", ':'), (V{"/opt/a", "", "/opt/b"}));
}

TEST(CoreText, NumberTextIsPercentG) {
  EXPECT_EQ(wh::number_text(0.1), "0.1");
  EXPECT_EQ(wh::number_text(2), "2");
  EXPECT_EQ(wh::number_text(1e-05), "1e-05");
  EXPECT_EQ(wh::number_text(1234567), "1.23457e+06");
  EXPECT_EQ(wh::number_text(-0.25), "-0.25");
}

TEST(CoreText, NumberTextWithMoreDigitsReadsBackExactly) {
  EXPECT_EQ(wh::number_text(0.1, 17), "0.10000000000000001");
  EXPECT_EQ(wh::number_text(static_cast<double>(0.1f), 9), "0.100000001");
  EXPECT_EQ(wh::number_text(1234567, 10), "1234567");
  for (const double v : {0.1, 1.0 / 3.0, -2.5e-300, 6.02214076e23, 1e308})
    EXPECT_EQ(std::stod(wh::number_text(v, 17)), v);
  for (const float v : {0.1f, 1.0f / 3.0f, -3.4e38f, 1e-30f})
    EXPECT_EQ(std::stof(wh::number_text(static_cast<double>(v), 9)), v);
}

TEST(CoreText, Utf8ErrorFindsTheFirstByteOfNoWellFormedCharacter) {
  EXPECT_EQ(wh::utf8_error(""), std::string::npos);
  EXPECT_EQ(wh::utf8_error("plain <robot/> \xc2\xb0" "C \xe2\x82\xac \xf0\x9f\xa4\x96"), std::string::npos);  // degree, euro, robot
  EXPECT_EQ(wh::utf8_error("ab\xed" "0"), 2u);         // a three-byte lead with one byte after it (the fuzzed URDF's end)
  EXPECT_EQ(wh::utf8_error("ab\xe2\x82"), 2u);        // cut by the end
  EXPECT_EQ(wh::utf8_error("10 \xb0" "C"), 3u);           // Latin-1's degree sign: a stray continuation byte
  EXPECT_EQ(wh::utf8_error("\xc0\xaf"), 0u);          // an overlong '/'
  EXPECT_EQ(wh::utf8_error("\xed\xa0\x80"), 0u);     // a surrogate
  EXPECT_EQ(wh::utf8_error("\xf4\x90\x80\x80"), 0u);  // past U+10FFFF
  EXPECT_EQ(wh::utf8_error("\xe3<link"), 0u);          // would swallow the '<'
}
