// Courses for the switching controller: spec parsing, continuous ground between segments, labels, extents, goal.
#include <gtest/gtest.h>

#include <cmath>

#include "core/math.hpp"
#include "core/error.hpp"
#include "terrain/terrain.hpp"
#include "terrain_test_util.hpp"

using namespace wh::terrain;
using terrain_test::shipped_levels;

namespace {

using wh::kPi;
double tan_deg(double d) { return std::tan(d * kPi / 180.0); }

std::string spec_error(const std::string& spec) {
  try {
    generate_course(parse_course(spec), shipped_levels());
  } catch (const wh::UsageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TerrainCourse, ParsesTypeDirectionLevelAndLength) {
  CourseSpec c = parse_course("flat@4,stairs-up:6,slope-down:8,rough-up:3@2.5, stairs-down@3:2");
  ASSERT_EQ(c.segments.size(), 5u);
  EXPECT_EQ(c.segments[0].type, Type::Flat);
  EXPECT_EQ(c.segments[0].direction, Direction::None);
  EXPECT_EQ(c.segments[0].level, 1);
  EXPECT_DOUBLE_EQ(c.segments[0].length, 4);
  EXPECT_EQ(c.segments[1].type, Type::Stairs);
  EXPECT_EQ(c.segments[1].direction, Direction::Up);
  EXPECT_EQ(c.segments[1].level, 6);
  EXPECT_DOUBLE_EQ(c.segments[1].length, 8) << "default length";
  EXPECT_EQ(c.segments[2].type, Type::Slope);
  EXPECT_EQ(c.segments[2].direction, Direction::Down);
  EXPECT_EQ(c.segments[3].type, Type::Rough);
  EXPECT_DOUBLE_EQ(c.segments[3].length, 2.5);
  EXPECT_EQ(c.segments[4].text, "stairs-down@3:2");
  EXPECT_EQ(c.segments[4].level, 2);
  EXPECT_DOUBLE_EQ(c.segments[4].length, 3);
}

TEST(TerrainCourse, SegmentsJoinWithContinuousGroundAndTheGoalAtTheFarEnd) {
  CourseSpec spec = parse_course("flat@4,stairs-up:6,slope-down:8,rough-up:3,stairs-down:2@3,slope-up:10@2");
  TerrainSet set = generate_course(spec, shipped_levels());
  EXPECT_EQ(set.mode, "course");
  EXPECT_EQ(set.course, spec.text);
  EXPECT_DOUBLE_EQ(set.course_width, 6);
  ASSERT_EQ(set.pieces.size(), 8u);  // spawn strip, 6 segments, end strip
  const std::vector<std::string> roles{"spawn", "course", "course", "course", "course", "course", "course", "end"};
  const std::vector<Type> types{Type::Flat, Type::Flat, Type::Stairs, Type::Slope, Type::Rough, Type::Stairs, Type::Slope, Type::Flat};
  const std::vector<double> lengths{1, 4, 8, 8, 8, 3, 2, 1};
  double x = 0;
  for (size_t k = 0; k < set.pieces.size(); ++k) {
    const Piece& p = set.pieces[k];
    EXPECT_EQ(p.kind, "segment");
    EXPECT_EQ(p.index, static_cast<int>(k));
    EXPECT_EQ(p.role, roles[k]) << k;
    EXPECT_EQ(p.type, types[k]) << k;
    EXPECT_NEAR(p.min[0], x, 1e-12) << k;
    EXPECT_NEAR(p.max[0], x + lengths[k], 1e-12) << k;
    EXPECT_EQ(p.min[1], 0.0);
    EXPECT_EQ(p.max[1], 6.0);
    EXPECT_EQ(p.origin[0], p.min[0]);
    x += lengths[k];
    if (p.heightfield) {
      // A heightfield covers just its own segment.
      EXPECT_NEAR(p.heightfield->x0, p.min[0], 1e-12);
      EXPECT_NEAR(p.heightfield->x1(), p.max[0], 1e-9);
      EXPECT_EQ(p.heightfield->nx, static_cast<int>(std::lround(lengths[k] / 0.1)) + 1);
      EXPECT_EQ(p.heightfield->ny, 61);
      EXPECT_TRUE(p.boxes.empty());
    }
  }
  EXPECT_EQ(set.pieces[2].level, 6);
  EXPECT_NEAR(set.pieces[2].step_height, 0.06, 1e-12);
  EXPECT_NEAR(set.pieces[3].slope_deg, 11.5, 1e-12);
  EXPECT_EQ(set.pieces[5].direction, Direction::Down);

  // Each segment starts at the height where the previous one ended; only a stair riser may jump.
  for (size_t k = 1; k < set.pieces.size(); ++k) {
    const Piece& prev = set.pieces[k - 1];
    const Piece& p = set.pieces[k];
    for (double y : {0.05, 2.9, 5.95}) {
      double end = prev.height_at(prev.max[0] - 1e-7, y);
      double start = p.height_at(p.min[0] + 1e-7, y);
      EXPECT_NEAR(p.origin[2], end, 1e-5) << "segment " << k;
      double jump = p.type == Type::Stairs ? (p.direction == Direction::Up ? 1 : -1) * p.step_height : 0.0;
      EXPECT_NEAR(start - end, jump, 1e-5) << "segment " << k << " y " << y;
    }
  }
  // The rough segment's noise fades out at both ends, and it is really there in between.
  const Heightfield& rough = *set.pieces[4].heightfield;
  double off = 0;
  for (int i = 1; i < rough.nx - 1; ++i)
    off = std::max(off, std::abs(rough.at(i, 30) - (set.pieces[4].origin[2] + i * 0.1 * tan_deg(4.30))));
  EXPECT_GT(off, 0.01);
  EXPECT_LE(off, 0.05 + 1e-5);

  double z_end = 8 * 0.06 - 8 * tan_deg(11.5) + 8 * tan_deg(4.30) - 3 * 0.02 + 2 * tan_deg(14.5);
  for (const Piece& p : set.pieces) {
    EXPECT_NEAR(p.goal.center[0], 34.5, 1e-12) << "goal at the end strip's centre";
    EXPECT_NEAR(p.goal.center[1], 3.0, 1e-12);
    EXPECT_NEAR(p.goal.center[2], z_end, 1e-5);
    EXPECT_DOUBLE_EQ(p.goal.radius, 0.1);
    EXPECT_EQ(p.spawn.min, (std::array<double, 2>{0, 0}));
    EXPECT_EQ(p.spawn.max, (std::array<double, 2>{1, 6}));
    EXPECT_EQ(p.spawn.z, 0.0);
  }
  EXPECT_NEAR(set.height_at(34.5, 3.0), z_end, 1e-5);
  EXPECT_EQ(set.height_at(0.5, 3.0), 0.0);
  EXPECT_EQ(set.world(3).size(), set.pieces.size()) << "one course is one world";
  // All boxes share one floor, 1 m below the lowest box top.
  double lowest = 0;
  for (const Piece& p : set.pieces)
    for (const Box& b : p.boxes) lowest = std::min(lowest, b.top());
  EXPECT_LT(lowest, -0.5) << "this course goes below its start";
  for (const Piece& p : set.pieces)
    for (const Box& b : p.boxes) EXPECT_NEAR(b.center[2] - 0.5 * b.size[2], lowest - 1.0, 1e-5);
}

TEST(TerrainCourse, SameSeedSameCourse) {
  CourseSpec a = parse_course("rough-up:5@4,rough-down:9@3");
  CourseSpec b = a;
  b.seed = 7;
  TerrainSet s1 = generate_course(a, shipped_levels()), s2 = generate_course(a, shipped_levels());
  TerrainSet s3 = generate_course(b, shipped_levels());
  EXPECT_EQ(s1.pieces[1].heightfield->heights, s2.pieces[1].heightfield->heights);
  EXPECT_NE(s1.pieces[1].heightfield->heights, s3.pieces[1].heightfield->heights);
}

TEST(TerrainCourse, MalformedSpecsNameTheSegment) {
  struct Case {
    std::string spec, expect;
  };
  std::vector<Case> cases = {
      {"stairs-sideways:3", "course segment 'stairs-sideways:3': unknown direction 'sideways'"},
      {"rough-up:11", "course segment 'rough-up:11': level 11 is out of range"},
      {"slope-up:x", "course segment 'slope-up:x': expected an integer level"},
      {"", "empty course spec"},
      {"  ", "empty course spec"},
      {"flat,,stairs-up", "segment 2 is empty"},
      {"flat-up@3", "course segment 'flat-up@3': flat takes no direction"},
      {"stairs:3", "course segment 'stairs:3': expected a direction: stairs-up or stairs-down"},
      {"hill-up:2", "course segment 'hill-up:2': unknown type 'hill'"},
      {"stairs-up@2.5", "course segment 'stairs-up@2.5': the stairs length 2.5 m is not a whole multiple of the step length"},
      {"slope-up@-1", "course segment 'slope-up@-1': expected a length in metres"},
      {"slope-up@abc", "course segment 'slope-up@abc': expected a length in metres"},
      {"slope-up:3:4", "expected one ':LEVEL', found two"},
      {"slope-up:0", "expected an integer level >= 1"},
      {"slope-up@0.05", "not a whole multiple of the resolution"},
  };
  for (const Case& c : cases) {
    std::string msg = spec_error(c.spec);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "spec '" << c.spec << "': " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  EXPECT_EQ(spec_error("flat@4,stairs-up:6,slope-down:8,rough-up:3"), "");
  CourseSpec narrow = parse_course("flat");
  narrow.width = 0.5;
  EXPECT_THROW(generate_course(narrow, shipped_levels()), wh::UsageError);
}
