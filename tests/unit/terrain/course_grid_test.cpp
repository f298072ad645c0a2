// Grids of random mixed courses (lib/terrain/course_grid): every ordered pair of kinds in every row, lengths in
// whole steps inside the range, levels by row, ground continuous at every junction, seeded and bad specs refused.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/error.hpp"
#include "terrain/terrain.hpp"
#include "terrain_test_util.hpp"

using namespace wh::terrain;
using terrain_test::shipped_levels;

namespace {
CourseGridSpec small_grid() {
  CourseGridSpec s;
  s.rows = 3;
  s.cols = 15;
  s.segments = 4;
  s.seed = 11;
  return s;
}
}  // namespace

TEST(TerrainCourseGrid, EveryRowHoldsEveryOrderedPairOfDifferentKinds) {
  const CourseGridSpec s = small_grid();  // 15 tiles x 3 junctions = 45 >= 42 pairs a row
  const auto tiles = course_grid_kinds(s);
  ASSERT_EQ(tiles.size(), 45u);
  for (int r = 0; r < s.rows; ++r) {
    std::set<std::pair<int, int>> pairs;
    for (int c = 0; c < s.cols; ++c) {
      const auto& t = tiles[static_cast<size_t>(r * s.cols + c)];
      ASSERT_EQ(t.size(), 4u);
      for (size_t k = 1; k < t.size(); ++k) {
        EXPECT_FALSE(t[k] == t[k - 1]) << "a junction joins two different kinds";
        pairs.insert({kind_index(t[k - 1]), kind_index(t[k])});
      }
    }
    EXPECT_EQ(pairs.size(), 42u) << "row " << r;
  }
}

TEST(TerrainCourseGrid, TilesAreCoursesAtTheirRowsLevelWithWholeStepLengthsAndContinuousGround) {
  const CourseGridSpec s = small_grid();
  const TerrainSet set = generate_course_grid(s, shipped_levels());
  EXPECT_EQ(set.mode, "courses");
  ASSERT_EQ(set.tile_count(), 45);
  ASSERT_EQ(set.tile_courses.size(), 45u);
  for (int t = 0; t < set.tile_count(); ++t) {
    const std::vector<const Piece*> world = set.world(t);
    ASSERT_EQ(world.size(), 6u);  // spawn, four segments, end
    EXPECT_EQ(&set.start_piece(t), world.front());
    EXPECT_EQ(world.front()->role, "spawn");
    EXPECT_EQ(world.back()->role, "end");
    const int level = 1 + t / s.cols;
    double length = 0;
    for (const Piece* p : world) {
      EXPECT_EQ(p->level, level);
      EXPECT_EQ(set.tile_of(*p), t);
      if (p->role != "course") continue;
      const double len = p->max[0] - p->min[0];
      EXPECT_GE(len, 2 - 1e-9);
      EXPECT_LE(len, 4 + 1e-9);
      EXPECT_NEAR(len, std::round(len), 1e-9) << "whole steps of 1 m";
      length += len;
    }
    // Continuous at every junction: each segment starts at the height the one before ends, up to the first riser
    // of stairs (rough noise aside).
    for (size_t k = 1; k < world.size(); ++k) {
      const Piece& a = *world[k - 1];
      const Piece& b = *world[k];
      EXPECT_NEAR(a.max[0], b.min[0], 1e-9);
      const double y = 0.5 * (b.min[1] + b.max[1]);
      if (a.type != Type::Rough && b.type != Type::Rough)
        EXPECT_NEAR(a.height_at(a.max[0] - 1e-6, y), b.height_at(b.min[0] + 1e-6, y), 0.011 * b.level + 1e-3)
            << "tile " << t << " junction " << k;
    }
    EXPECT_NEAR(world.back()->goal.center[0], world.back()->min[0] + 0.5, 1e-9);
    EXPECT_GT(length, 0);
  }
}

TEST(TerrainCourseGrid, SameSeedSameGridOtherSeedOtherKinds) {
  CourseGridSpec s = small_grid();
  const auto a = course_grid_kinds(s), b = course_grid_kinds(s);
  EXPECT_EQ(a, b);
  s.seed = 12;
  EXPECT_NE(course_grid_kinds(s), a);
}

TEST(TerrainCourseGrid, RefusesBadSpecs) {
  auto error = [](CourseGridSpec s) {
    try {
      generate_course_grid(s, shipped_levels());
    } catch (const wh::UsageError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CourseGridSpec s = small_grid();
  s.min_length = 0.2;
  s.max_length = 0.5;
  EXPECT_NE(error(s).find("hold no whole number of steps"), std::string::npos) << error(s);
  s = small_grid();
  s.segments = 0;
  EXPECT_NE(error(s).find("segments"), std::string::npos);
  s = small_grid();
  s.rows = 11;  // the shipped table has 10 levels
  EXPECT_NE(error(s).find("levels table"), std::string::npos) << error(s);
  s = small_grid();
  s.kinds = {Kind{}, Kind{}};
  EXPECT_NE(error(s).find("listed twice"), std::string::npos);
}
