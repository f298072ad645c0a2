// metrics: Wilson intervals, grouping and counting on hand-made episodes, and the table renderers.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "metrics/analysis.hpp"

using namespace wh::metrics;

namespace {
Episode ep(const std::string& terrain, int level, bool success, double speed = 1.0, double energy = 10.0,
           double distance = 5.0) {
  Episode e;
  e.controller = "c";
  e.terrain = terrain;
  e.direction = "up";
  e.level = level;
  e.success = success;
  e.fell = !success;
  e.mean_speed = speed;
  e.max_speed = 2 * speed;
  e.energy = energy;
  e.distance_covered = distance;
  e.mean_torque = 3.0;
  e.duration = 30;
  return e;
}
}  // namespace

TEST(MetricsWilson, MatchesHandComputedValues) {
  // k = 8, n = 10: the classic textbook values 0.490 .. 0.943.
  auto [lo, hi] = wilson_interval(8, 10);
  EXPECT_NEAR(lo, 0.4902, 1e-3);
  EXPECT_NEAR(hi, 0.9433, 1e-3);
  auto [lo0, hi0] = wilson_interval(0, 20);
  EXPECT_DOUBLE_EQ(lo0, 0.0);
  EXPECT_NEAR(hi0, 0.1611, 1e-3);
  auto [lon, hin] = wilson_interval(0, 0);
  EXPECT_EQ(lon, 0.0);
  EXPECT_EQ(hin, 1.0);
}

TEST(MetricsSuccess, CountsAndRatesPerGroup) {
  std::vector<Episode> es{ep("stairs", 1, true), ep("stairs", 1, false), ep("stairs", 1, true), ep("stairs", 2, false),
                          ep("slope", 1, true)};
  Table t = success_table(es, GroupBy{});
  ASSERT_EQ(t.rows.size(), 3u);  // (slope,1) (stairs,1) (stairs,2), sorted by key
  // columns: controller terrain direction level episodes successes success_rate ci95_low ci95_high falls
  EXPECT_EQ(t.rows[1][1].text(true), "stairs");
  EXPECT_EQ(t.rows[1][4].text(true), "3");
  EXPECT_EQ(t.rows[1][5].text(true), "2");
  EXPECT_NEAR(std::get<double>(t.rows[1][6].value), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(t.rows[1][9].text(true), "1");
  EXPECT_EQ(t.rows[2][5].text(true), "0");
}

TEST(MetricsSuccess, GroupByDropsColumns) {
  std::vector<Episode> es{ep("stairs", 1, true), ep("stairs", 2, false), ep("slope", 1, true)};
  Table t = success_table(es, parse_group_by("terrain"));
  ASSERT_EQ(t.columns[0], "terrain");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][1].text(true), "2");  // stairs: 2 episodes
  EXPECT_THROW(parse_group_by("terrain,colour"), wh::UsageError);
}

TEST(MetricsEpisodes, MeansAndEnergyPerMetre) {
  std::vector<Episode> es{ep("flat", 1, true, 1.0, 10.0, 5.0), ep("flat", 1, true, 3.0, 30.0, 10.0)};
  Table t = episode_table(es, parse_group_by("terrain"));
  // terrain episodes success_rate mean_speed peak_speed mean_torque energy energy_per_m duration distance
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows[0][3].value), 2.0);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows[0][4].value), 6.0);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows[0][6].value), 20.0);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows[0][7].value), 2.5);  // (10/5 + 30/10) / 2
}

TEST(MetricsTable, RendersEveryFormat) {
  Table t;
  t.columns = {"name", "value"};
  t.add({Cell("a,b"), Cell(0.5, 2)});
  t.add({Cell("c"), Cell(12.25, 2)});
  EXPECT_EQ(t.render(Format::Csv), "name,value\n\"a,b\",0.5\nc,12.25\n");
  EXPECT_EQ(t.render(Format::Json), "{\"name\":\"a,b\",\"value\":0.5}\n{\"name\":\"c\",\"value\":12.25}\n");
  EXPECT_EQ(t.render(Format::Table), "name  value\na,b    0.50\nc     12.25\n");
  EXPECT_EQ(t.render(Format::Markdown), "| name | value |\n|------|------:|\n| a,b  |  0.50 |\n| c    | 12.25 |\n");
  EXPECT_THROW(parse_format("xml"), wh::UsageError);
}

TEST(MetricsSummary, OneRowPerControllerInFirstSeenOrderWithSelectionWhereGiven) {
  std::vector<Episode> es{ep("stairs", 1, true, 1.0), ep("stairs", 2, false, 3.0), ep("stairs", 1, true, 2.0)};
  es[0].controller = es[1].controller = "zeta";  // not alphabetical: the inputs' order is kept
  es[2].controller = "alpha";
  Table sel;
  sel.columns = {"controller", "selection_accuracy", "mean_delay_s", "switches_per_episode"};
  sel.add({Cell("zeta"), Cell(0.75, 4), Cell(1.5, 2), Cell(4.0, 2)});
  Table t = summary_table(es, sel);
  ASSERT_EQ(t.rows.size(), 2u);
  auto col = [&](const std::string& c) {
    for (size_t i = 0; i < t.columns.size(); ++i)
      if (t.columns[i] == c) return i;
    ADD_FAILURE() << "no column " << c;
    return size_t{0};
  };
  EXPECT_EQ(t.rows[0][0].text(false), "zeta");
  EXPECT_EQ(t.rows[0][col("episodes")].text(false), "2");
  EXPECT_EQ(t.rows[0][col("successes")].text(false), "1");
  EXPECT_EQ(t.rows[0][col("falls")].text(false), "1");
  EXPECT_EQ(t.rows[0][col("selection_accuracy")].text(true), "0.75");
  EXPECT_EQ(t.rows[0][col("mean_speed")].text(true), "2");
  EXPECT_EQ(t.rows[0][col("peak_speed")].text(true), "6");
  EXPECT_EQ(t.rows[1][0].text(false), "alpha");
  EXPECT_EQ(t.rows[1][col("selection_accuracy")].text(true), "");  // no selection records: blank, not zero
  EXPECT_EQ(t.rows[1][col("success_rate")].text(true), "1");
}
