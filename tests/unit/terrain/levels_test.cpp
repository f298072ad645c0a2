// The difficulty table (lib/terrain/levels): the shipped table is Table II of the paper, and malformed tables fail
// naming the file and the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "io/output_file.hpp"
#include "terrain/terrain.hpp"
#include "terrain_test_util.hpp"
#include "../test_support.hpp"

using namespace wh::terrain;
using terrain_test::grid_of;
using terrain_test::kTableII;
using terrain_test::shipped_levels;

TEST(TerrainLevels, ShippedTableIsTableII) {
  const LevelTable& t = shipped_levels();
  ASSERT_EQ(t.count(), 10);
  for (const auto& row : kTableII) {
    const Level& l = t.at(row.level);
    EXPECT_EQ(l.level, row.level);
    EXPECT_DOUBLE_EQ(l.step_height, row.step);
    EXPECT_DOUBLE_EQ(l.smooth_slope_deg, row.smooth_deg);
    EXPECT_DOUBLE_EQ(l.rough_slope_deg, row.rough_deg);
  }
  EXPECT_THROW(t.at(0), wh::UsageError);
  EXPECT_THROW(t.at(11), wh::UsageError);
}

TEST(TerrainLevels, MalformedTablesNameTheLine) {
  const std::string header = "level,stair_step_height_m,smooth_slope_deg,rough_slope_deg\n";
  auto err = [](const std::string& text) -> std::string {
    try {
      parse_levels(text, "lv.csv");
    } catch (const wh::Error& e) {
      return e.what();
    }
    return "";
  };
  LevelTable ok = parse_levels("# comment\n\n" + header + "1,0.01,0,0\n2,0.02,2.87,3.0\n", "lv.csv");
  ASSERT_EQ(ok.count(), 2);
  EXPECT_DOUBLE_EQ(ok.at(2).rough_slope_deg, 3.0);
  EXPECT_EQ(err("level,step\n1,0.01\n"), "lv.csv: line 1: expected the header '" + header.substr(0, header.size() - 1) + "'");
  EXPECT_EQ(err(header + "1,0.01,x,0\n"), "lv.csv: line 2: expected a number in column 3, found 'x'");
  EXPECT_EQ(err(header + "1,0.01,0\n"), "lv.csv: line 2: expected 4 comma-separated values, found 3");
  EXPECT_EQ(err(header + "1,0.01,0,0\n3,0.03,1,1\n"), "lv.csv: line 3: expected level 2 (levels count up from 1 without gaps)");
  EXPECT_EQ(err(header + "1,-0.01,0,0\n"), "lv.csv: line 2: expected a step height in [0, 10] m");
  EXPECT_EQ(err(header), "lv.csv: expected at least one level after the header");
  EXPECT_EQ(err("# only a comment\n"), "lv.csv: expected the header '" + header.substr(0, header.size() - 1) + "', found no data");
  try {
    read_levels("/nonexistent/levels.csv");
    ADD_FAILURE();
  } catch (const wh::Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/levels.csv: cannot open", 0), 0u);
  }
  // A table with fewer levels than the grid needs is a usage error that names the table.
  try {
    generate_grid(grid_of(Type::Flat, Direction::None, 3, 1), ok);
    ADD_FAILURE();
  } catch (const wh::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("lv.csv has levels 1..2"), std::string::npos) << e.what();
  }
}

TEST(TerrainLevels, AnglesRangeOutOfRangeLevelsAndFilesNameTheTable) {
  const std::string header = "level,stair_step_height_m,smooth_slope_deg,rough_slope_deg\n";
  try {
    parse_levels(header + "1,0.01,0,90\n", "lv.csv");
    ADD_FAILURE() << "a 90 degree slope was accepted";
  } catch (const wh::Error& e) {
    EXPECT_STREQ(e.what(), "lv.csv: line 2: expected slope angles in [0, 90) degrees");
  }
  const LevelTable t = parse_levels(header + "1,0.01,0,0\n", "lv.csv");
  EXPECT_EQ(t.source, "lv.csv");
  try {
    t.at(2);
    ADD_FAILURE() << "level 2 of a one-level table was accepted";
  } catch (const wh::UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("level 2 is out of range: the levels table lv.csv has levels 1..1", 0), 0u)
        << e.what();
  }
  // read_levels reads the same table from a file, and refuses a directory by name.
  const std::string dir = wh::test::temp_dir("levels");
  const std::string path = dir + "/lv.csv";
  wh::io::write_file(path, header + "1,0.01,0,0\n2,0.02,2.87,3\n");
  const LevelTable f = read_levels(path);
  ASSERT_EQ(f.count(), 2);
  EXPECT_EQ(f.source, path);
  EXPECT_DOUBLE_EQ(f.at(2).smooth_slope_deg, 2.87);
  try {
    read_levels(dir);
    ADD_FAILURE() << "a directory was read as a table";
  } catch (const wh::Error& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": is a directory, expected a levels table (CSV)");
  }
  std::filesystem::remove_all(dir);
}
