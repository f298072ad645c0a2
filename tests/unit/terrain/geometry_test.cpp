// The terrain model's geometry (lib/terrain/geometry): heights from boxes and heightfields (shared faces count
// for both sides, NaN off the ground), spawn points on the strip's centre line, and the piece and tile of a point.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "terrain/terrain.hpp"

using namespace wh::terrain;

namespace {

// A 2 m x 1 m piece at the origin: a 1 m box 0.2 m high on its left half, a rising heightfield on its right half.
Piece two_halves(int index) {
  Piece p;
  p.index = index;
  p.min = {0, 0};
  p.max = {2, 1};
  p.boxes.push_back({{0.5, 0.5, -0.4}, {1, 1, 1.2}});
  Heightfield hf;
  hf.x0 = 1;
  hf.y0 = 0;
  hf.cell = 0.5;
  hf.nx = 3;
  hf.ny = 3;
  hf.heights = {0, 0.5, 1, 0, 0.5, 1, 0, 0.5, 1};
  p.heightfield = hf;
  return p;
}

}  // namespace

TEST(TerrainGeometry, HeightsFromBoxesAndHeightfields) {
  const Piece p = two_halves(0);
  EXPECT_DOUBLE_EQ(p.height_at(0.3, 0.5), 0.2);
  EXPECT_DOUBLE_EQ(p.height_at(1.25, 0.5), 0.25);  // bilinear between samples
  EXPECT_DOUBLE_EQ(p.height_at(2.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(p.height_at(1.0, 0.5), 0.2);    // the shared face: the higher side
  EXPECT_TRUE(std::isnan(p.height_at(2.5, 0.5)));  // off the piece
  EXPECT_FLOAT_EQ(static_cast<float>(p.heightfield->min_height()), 0.f);
  EXPECT_FLOAT_EQ(static_cast<float>(p.heightfield->max_height()), 1.f);
  TerrainSet set;
  set.pieces = {p};
  EXPECT_DOUBLE_EQ(set.height_at(1.75, 0.2), 0.75);
  EXPECT_TRUE(std::isnan(set.height_at(-1, 0)));
}

TEST(TerrainGeometry, SpawnPointsStayOnTheCentreLineInsideTheMargins) {
  SpawnStrip s;
  s.min = {0, 0};
  s.max = {1, 4};
  s.z = 0.3;
  s.margin = 0.5;
  wh::Rng rng(4);
  for (int i = 0; i < 100; ++i) {
    const auto at = s.sample(rng);
    EXPECT_DOUBLE_EQ(at[0], 0.5);
    EXPECT_GE(at[1], 0.5);
    EXPECT_LE(at[1], 3.5);
    EXPECT_DOUBLE_EQ(at[2], 0.3);
  }
  EXPECT_EQ(s.centre(), (std::array<double, 3>{0.5, 2, 0.3}));
}

TEST(TerrainGeometry, PiecesAndTilesOfAPoint) {
  Piece a = two_halves(0), b = two_halves(1);
  for (Piece* p : {&a, &b}) p->kind = "segment";
  b.min = {2, 0};
  b.max = {4, 1};
  b.approach = Approach{Type::Stairs, Direction::Up, 3, 2.0, 3.0};
  const std::vector<const Piece*> world{&a, &b};
  EXPECT_EQ(&piece_under(world, 3.0, 0.5), &b);
  EXPECT_EQ(&piece_under(world, 9.0, 7.0), &b) << "off every piece: the nearest along x";
  EXPECT_EQ(kind_at(b, 2.5), (Kind{Type::Stairs, Direction::Up}));
  EXPECT_EQ(level_at(b, 2.5), 3);
  EXPECT_EQ(kind_at(b, 3.5), (Kind{Type::Flat, Direction::None}));
  TerrainSet course;
  course.mode = "course";
  course.pieces = {a, b};
  EXPECT_EQ(course.tile_count(), 1);
  EXPECT_EQ(course.world(0).size(), 2u);
  EXPECT_EQ(course.tile_of(course.pieces[1]), 0);
  TerrainSet grid;
  grid.pieces = {a, b};
  EXPECT_EQ(grid.tile_count(), 2);
  EXPECT_EQ(grid.start_piece(1).index, 1);
  EXPECT_THROW(grid.tile(2), wh::Error);
}
