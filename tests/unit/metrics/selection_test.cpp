// metrics selection on hand-made steps: accuracy, switches, the delay after a change of terrain, and bins.
#include <gtest/gtest.h>

#include <variant>

#include "core/error.hpp"
#include "metrics/selection.hpp"

using namespace wh::metrics;

namespace {

double number(const Cell& c) {
  if (const auto* d = std::get_if<double>(&c.value)) return *d;
  return static_cast<double>(std::get<long long>(c.value));
}

}  // namespace

TEST(MetricsSelection, CountsAccuracySwitchesAndDelays) {
  // Episode 0: flat, then stairs-up from t = 0.3; the stairs expert takes over at t = 0.5 (delay 0.2).
  // Episode 1: flat, then slope-up from t = 0.2, never served before the episode ends (unresolved).
  const std::vector<SelectionStep> steps{
      {"moe", 0, 0.1, "flat", "flat"},      {"moe", 0, 0.2, "flat", "flat"},
      {"moe", 0, 0.3, "stairs-up", "flat"}, {"moe", 0, 0.4, "stairs-up", "flat"},
      {"moe", 0, 0.5, "stairs-up", "stairs-up"}, {"moe", 1, 0.1, "flat", "stairs-up"},
      {"moe", 1, 0.2, "slope-up", "flat"},  {"moe", 1, 0.3, "slope-up", "flat"}};
  const Table t = selection_table(steps);
  ASSERT_EQ(t.rows.size(), 1u);
  ASSERT_EQ(t.columns[3], "selection_accuracy");
  const auto& r = t.rows[0];
  EXPECT_EQ(number(r[1]), 2);                  // episodes
  EXPECT_EQ(number(r[2]), 8);                  // steps
  EXPECT_DOUBLE_EQ(number(r[3]), 3.0 / 8.0);   // flat, flat, stairs-up right
  EXPECT_DOUBLE_EQ(number(r[4]), 1.0);         // switches: one in each episode (flat -> stairs, stairs -> flat)
  EXPECT_EQ(number(r[5]), 2);                  // changes
  EXPECT_EQ(number(r[6]), 1);                  // resolved
  EXPECT_NEAR(number(r[7]), 0.2, 1e-12);       // mean delay
  const Table bins = selection_time_table(steps, 0.25);
  ASSERT_EQ(bins.rows.size(), 2u);             // (0, 0.25] and (0.25, 0.5]
  EXPECT_EQ(number(bins.rows[0][3]), 4);
  EXPECT_DOUBLE_EQ(number(bins.rows[0][4]), 0.5);
  EXPECT_THROW(selection_time_table(steps, 0), wh::UsageError);
}
