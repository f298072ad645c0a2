// Terrain streams (lib/terrain/stream): a set written and read back keeps its header and pieces, and streams
// that break the rules across records (a missing tile, too many boxes) are refused.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"
#include "core/limits.hpp"
#include "io/stream.hpp"
#include "terrain/terrain.hpp"
#include "terrain_test_util.hpp"
#include "../test_support.hpp"

using namespace wh::terrain;
using terrain_test::expect_same;
using terrain_test::grid_of;
using terrain_test::shipped_levels;

TEST(TerrainStream, RoundTripThroughAFile) {
  std::string path = wh::test::temp_dir("terrain_test") + "/grid.mp";
  GridSpec spec = grid_of(Type::Rough, Direction::Down, 3, 4);
  spec.first_level = 2;
  spec.seed = 99;
  TerrainSet set = generate_grid(spec, shipped_levels());
  {
    wh::io::Writer w(path);
    wh::io::Map args;
    args.put("seed", "99");
    write_terrain(w, set, "terrain_test 0", args);
    w.commit();
  }
  TerrainSet back = read_terrain(path);
  EXPECT_EQ(back.mode, "grid");
  EXPECT_EQ(back.rows, 3);
  EXPECT_EQ(back.cols, 4);
  EXPECT_EQ(back.type, Type::Rough);
  EXPECT_EQ(back.direction, Direction::Down);
  EXPECT_EQ(back.first_level, 2);
  EXPECT_EQ(back.seed, 99u);
  EXPECT_DOUBLE_EQ(back.tile_size, 10);
  EXPECT_DOUBLE_EQ(back.resolution, 0.1);
  EXPECT_DOUBLE_EQ(back.rough_cell, 0.2);
  EXPECT_DOUBLE_EQ(back.rough_amplitude, 0.05);
  ASSERT_EQ(back.levels.size(), 10u);
  EXPECT_DOUBLE_EQ(back.levels[9].rough_slope_deg, 14.5);
  ASSERT_EQ(back.pieces.size(), set.pieces.size());
  for (size_t k = 0; k < set.pieces.size(); ++k) expect_same(set.pieces[k], back.pieces[k]);
  EXPECT_EQ(back.height_at(25.3, 14.2), set.height_at(25.3, 14.2));

  // A grid stream missing its last tile is refused.
  {
    wh::io::Writer w(path);
    TerrainSet cut = set;
    cut.pieces.pop_back();
    write_terrain(w, cut, "terrain_test 0", wh::io::Map());
    w.commit();
  }
  try {
    read_terrain(path);
    ADD_FAILURE() << "a short grid was accepted";
  } catch (const wh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("11 tiles, expected rows * cols = 12"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(wh::test::temp_dir("terrain_test"));
}

// A stream may hold at most kMaxTerrainBoxes boxes: more would make every physics step crawl (the reader
// refuses what terrain-gen would never write, e.g. a hand-made or corrupted stream).
TEST(TerrainStream, WithTooManyBoxesIsRefused) {
  std::string path = wh::test::temp_dir("terrain_boxes") + "/grid.mp";
  TerrainSet set = generate_grid(grid_of(Type::Stairs, Direction::Up, 1, 2), shipped_levels());
  Piece& p = set.pieces[1];
  const Box b = p.boxes.back();
  p.boxes.resize(wh::kMaxTerrainBoxes - set.pieces[0].boxes.size() + 1, b);  // one over, in the last tile
  auto write = [&] {
    wh::io::Writer w(path);
    write_terrain(w, set, "terrain_test 0", wh::io::Map());
    w.commit();
  };
  write();
  try {
    read_terrain(path);
    ADD_FAILURE() << "a stream of more than kMaxTerrainBoxes boxes was accepted";
  } catch (const wh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("at most 100000 boxes"), std::string::npos) << e.what();
  }
  p.boxes.pop_back();  // exactly the limit: accepted
  write();
  EXPECT_EQ(read_terrain(path).pieces[1].boxes.size(), p.boxes.size());
  std::filesystem::remove_all(wh::test::temp_dir("terrain_boxes"));
}
