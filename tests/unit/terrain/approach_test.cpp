// Junction tiles (lib/terrain/approach): the approach's geometry and place, continuity into the tile's own kind,
// the labels kind_at and level_at give, the columns' cycle, records, and the checks.
#include <gtest/gtest.h>

#include <cmath>

#include "core/math.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/record.hpp"
#include "terrain/terrain.hpp"
#include "terrain_test_util.hpp"

using namespace wh::terrain;
using terrain_test::grid_of;
using terrain_test::shipped_levels;

namespace {

using wh::kPi;

GridSpec junction_grid(Kind own, std::vector<Kind> approaches, int rows = 10, int cols = 1) {
  GridSpec s = grid_of(own.type, own.direction, rows, cols);
  s.approaches = std::move(approaches);
  return s;
}

std::string error_key(const GridSpec& s) {
  try {
    generate_grid(s, shipped_levels());
  } catch (const wh::BadValue& e) {
    return e.key;
  } catch (const wh::UsageError& e) {
    return std::string("usage: ") + e.what();
  }
  return "no error";
}

}  // namespace

TEST(TerrainApproach, SlopeDownIntoStairsUpAtLevel10HasTheExactProfile) {
  const Kind stairs_up{Type::Stairs, Direction::Up}, slope_down{Type::Slope, Direction::Down};
  TerrainSet set = generate_grid(junction_grid(stairs_up, {slope_down}), shipped_levels());
  const Piece& p = set.pieces[9];  // level 10: 14.5 degrees, 10 cm steps
  const double x0 = p.origin[0], y = p.origin[1] + 5.0;
  ASSERT_TRUE(p.approach.has_value());
  EXPECT_NEAR(p.approach->x0, x0 + 1.0, 1e-9);
  EXPECT_NEAR(p.approach->x1, x0 + 4.0, 1e-9);
  EXPECT_EQ(p.approach->level, 10);
  EXPECT_NEAR(p.approach->slope_deg, 14.5, 1e-9);
  const double bottom = -3.0 * std::tan(14.5 * kPi / 180.0);
  EXPECT_NEAR(p.height_at(x0 + 0.5, y), 0.0, 1e-6);                               // spawn strip
  EXPECT_NEAR(p.height_at(x0 + 2.5, y), -1.5 * std::tan(14.5 * kPi / 180.0), 1e-5);  // half way down
  EXPECT_NEAR(p.height_at(x0 + 3.99, y), bottom + 0.01 * std::tan(14.5 * kPi / 180.0), 1e-4);
  // Five 1 m treads from the slope's foot, 10 cm each, then the end strip at the last tread's height.
  for (int k = 1; k <= 5; ++k) EXPECT_NEAR(p.height_at(x0 + 3.5 + k, y), bottom + 0.1 * k, 1e-5) << "tread " << k;
  EXPECT_NEAR(p.height_at(x0 + 9.5, y), bottom + 0.5, 1e-5);
  EXPECT_NEAR(p.goal.center[2], bottom + 0.5, 1e-5);
  EXPECT_EQ(p.boxes.size(), 6u);  // five treads and the end strip; the spawn strip is in the heightfield
  ASSERT_TRUE(p.heightfield.has_value());
  EXPECT_NEAR(p.heightfield->x1(), x0 + 4.0, 1e-9);
}

TEST(TerrainApproach, KindAndLevelLabelTheApproachApart) {
  const Kind rough_down{Type::Rough, Direction::Down}, stairs_down{Type::Stairs, Direction::Down};
  TerrainSet set = generate_grid(junction_grid(rough_down, {stairs_down}, 3), shipped_levels());
  const Piece& p = set.pieces[2];
  const double x0 = p.origin[0];
  EXPECT_EQ(kind_at(p, x0 + 0.5), rough_down);  // the spawn strip belongs to the tile
  EXPECT_EQ(kind_at(p, x0 + 1.0), stairs_down);
  EXPECT_EQ(kind_at(p, x0 + 3.99), stairs_down);
  EXPECT_EQ(kind_at(p, x0 + 4.0), rough_down);
  EXPECT_EQ(level_at(p, x0 + 2.0), 3);
  Piece plain = generate_grid(grid_of(Type::Rough, Direction::Down, 1), shipped_levels()).pieces[0];
  EXPECT_FALSE(plain.approach.has_value());
  EXPECT_EQ(kind_at(plain, plain.origin[0] + 2.0), rough_down);
}

TEST(TerrainApproach, ColumnsCycleThroughTheApproaches) {
  const Kind flat{Type::Flat, Direction::None}, stairs_down{Type::Stairs, Direction::Down};
  TerrainSet set = generate_grid(junction_grid({Type::Slope, Direction::Up}, {flat, stairs_down}, 2, 3), shipped_levels());
  ASSERT_EQ(set.pieces.size(), 6u);
  for (const Piece& p : set.pieces) {
    ASSERT_TRUE(p.approach.has_value());
    const Kind want = p.col % 2 == 0 ? flat : stairs_down;
    EXPECT_EQ(Kind({p.approach->type, p.approach->direction}), want) << "tile " << p.index;
    EXPECT_EQ(p.approach->level, p.level);
  }
  EXPECT_EQ(set.approaches, (std::vector<Kind>{flat, stairs_down}));
}

// Every pair of kinds at every level: the ground is continuous but for the risers, each at most one step high.
TEST(TerrainApproach, EveryJunctionIsContinuousButForItsRisers) {
  for (const Kind& own : all_kinds()) {
    std::vector<Kind> others;
    for (const Kind& k : all_kinds())
      if (!(k == own)) others.push_back(k);
    TerrainSet set = generate_grid(junction_grid(own, others, 10, 6), shipped_levels());
    for (const Piece& p : set.pieces) {
      const double step = set.levels[static_cast<size_t>(p.level - 1)].step_height;
      const double y = p.origin[1] + 5.0;
      double prev = p.height_at(p.origin[0] + 0.005, y);
      for (int i = 1; i < 999; ++i) {
        const double h = p.height_at(p.origin[0] + 0.005 + 0.01 * i, y);
        ASSERT_TRUE(std::isfinite(h));
        // A cm further, slopes rise at most tan(14.5 deg) cm and the rough noise 0.5 cm (10 cm over its 20 cm cell).
        ASSERT_LE(std::abs(h - prev), step + 0.01 * (std::tan(14.5 * kPi / 180.0) + 0.5) + 1e-4)
            << kind_name(own) << " tile " << p.index << " at x " << 0.005 + 0.01 * i;
        prev = h;
      }
      EXPECT_NEAR(p.height_at(p.origin[0] + 0.5, y), 0.0, 1e-6) << "spawn strip, tile " << p.index;
    }
  }
}

TEST(TerrainApproach, RecordsKeepTheApproach) {
  const Kind flat{Type::Flat, Direction::None}, rough_up{Type::Rough, Direction::Up};
  TerrainSet set = generate_grid(junction_grid(flat, {rough_up}, 4), shipped_levels());
  const Piece& p = set.pieces[3];
  wh::io::Map m = to_record(p);
  std::string bytes = m.bytes();
  msgpack::object_handle h = msgpack::unpack(bytes.data(), bytes.size());
  Piece back = from_record(wh::io::Fields(h.get(), "record"));
  ASSERT_TRUE(back.approach.has_value());
  EXPECT_EQ(Kind({back.approach->type, back.approach->direction}), rough_up);
  EXPECT_EQ(back.approach->x0, p.approach->x0);
  EXPECT_EQ(back.approach->x1, p.approach->x1);
  EXPECT_EQ(back.approach->slope_deg, p.approach->slope_deg);
  EXPECT_EQ(back.approach->rough_amplitude, p.approach->rough_amplitude);
  EXPECT_EQ(header_extra(set).bytes().find("approaches") != std::string::npos, true);
}

TEST(TerrainApproach, RefusesWhatCannotBeBuilt) {
  const Kind stairs_up{Type::Stairs, Direction::Up}, slope_up{Type::Slope, Direction::Up};
  EXPECT_EQ(error_key(junction_grid(stairs_up, {stairs_up})), "approach");
  GridSpec too_long = junction_grid(slope_up, {stairs_up});
  too_long.approach_length = 8;
  EXPECT_EQ(error_key(too_long), "approach-length");
  GridSpec zero = too_long;
  zero.approach_length = 0;
  EXPECT_EQ(error_key(zero), "approach-length");
  // A stairs approach of 2.5 m is not a whole number of 1 m treads; nor are the 5.5 m of stairs it leaves.
  GridSpec half = junction_grid(slope_up, {stairs_up});
  half.approach_length = 2.5;
  EXPECT_NE(error_key(half).find("step length"), std::string::npos);
  GridSpec own_half = junction_grid(stairs_up, {slope_up});
  own_half.approach_length = 2.5;
  EXPECT_NE(error_key(own_half).find("step length"), std::string::npos);
  GridSpec fine = junction_grid(slope_up, {Kind{Type::Flat, Direction::None}});
  fine.approach_length = 2.5;
  EXPECT_EQ(error_key(fine), "no error");
}
