// The observation history: the window is the last rows, oldest first, contiguous, with their tags.
#include <gtest/gtest.h>

#include "control/history.hpp"

using wh::control::ObsHistory;

TEST(ControlHistory, WindowIsTheLastRowsOldestFirst) {
  ObsHistory h(3, 2);
  EXPECT_FALSE(h.full());
  for (int i = 0; i < 7; ++i) {
    const float obs[2] = {static_cast<float>(i), static_cast<float>(10 * i)};
    h.push(obs, i < 5 ? 1 : 2);
    if (i < 2) EXPECT_FALSE(h.full());
    if (i >= 2) {
      ASSERT_TRUE(h.full());
      for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(h.window()[2 * j], static_cast<float>(i - 2 + j));
        EXPECT_EQ(h.window()[2 * j + 1], static_cast<float>(10 * (i - 2 + j)));
      }
    }
  }
  // Rows 4, 5, 6: tags 1, 2, 2.
  EXPECT_EQ(h.tag(0), 1);
  EXPECT_EQ(h.tag(2), 2);
  EXPECT_FALSE(h.uniform());
  h.clear();
  EXPECT_EQ(h.count(), 0);
  EXPECT_FALSE(h.full());
}
