// The selector (lib/selector/selector): which rows of a history window it sees.
#include <gtest/gtest.h>

#include <vector>

#include "selector/selector.hpp"

using namespace wh;
using namespace wh::selector;

TEST(SelectorWindow, SubsampleEndsAtTheNewestRow) {
  const WindowShape s{10, 4};  // rows 1, 5, 9
  EXPECT_EQ(s.rows(), 3);
  EXPECT_EQ(s.first(), 1);
  std::vector<float> window(10 * 2), out(3 * 2);
  for (int i = 0; i < 20; ++i) window[static_cast<size_t>(i)] = static_cast<float>(i);
  subsample(s, 2, window.data(), out.data());
  EXPECT_EQ(out, (std::vector<float>{2, 3, 10, 11, 18, 19}));
}
