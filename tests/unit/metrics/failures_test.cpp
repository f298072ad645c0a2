// Where failed episodes ended on a course, on hand-made layouts with junctions at known x: the radius either side
// (its bound included), the nearer of two junctions, the kinds, the strips; the layouts read from terrain records;
// and the report reading a rollout's episode records against its terrain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/bad_value.hpp"
#include "io/stream.hpp"
#include "metrics/failures.hpp"
#include "metrics/report.hpp"
#include "terrain/terrain.hpp"
#include "../test_support.hpp"

using namespace wh;

namespace {

// A course segment record's piece: [x0, x1) of one kind, in tile (row, col).
terrain::Piece segment(const std::string& role, double x0, double x1, const std::string& kind, int row = 0, int col = 0) {
  terrain::Piece p;
  p.kind = "segment";
  p.role = role;
  p.row = row;
  p.col = col;
  p.min = {x0, 0};
  p.max = {x1, 6};
  const terrain::Kind k = terrain::parse_kind(kind);
  p.type = k.type;
  p.direction = k.direction;
  return p;
}

// Spawn strip [x, x + 1), then flat 3 m, stairs up 6 m, slope down 2 m, rough up 8 m, and the end strip: junctions
// at x + 4 (flat>stairs-up), x + 10 (stairs-up>slope-down) and x + 12 (slope-down>rough-up).
std::vector<terrain::Piece> course_at(double x, int row = 0, int col = 0) {
  return {segment("spawn", x, x + 1, "flat", row, col), segment("course", x + 1, x + 4, "flat", row, col),
          segment("course", x + 4, x + 10, "stairs-up", row, col), segment("course", x + 10, x + 12, "slope-down", row, col),
          segment("course", x + 12, x + 20, "rough-up", row, col), segment("end", x + 20, x + 21, "flat", row, col)};
}

terrain::TerrainSet one_course() {
  terrain::TerrainSet set;
  set.mode = "course";
  set.rows = 1;
  set.cols = 6;
  set.pieces = course_at(0);
  for (size_t i = 0; i < set.pieces.size(); ++i) set.pieces[i].index = static_cast<int>(i);
  return set;
}

std::string where_at(double x, double radius = metrics::kJunctionRadius) {
  const metrics::Place p = metrics::place_on(metrics::course_layouts(one_course(), "c.mp")[0], x, radius);
  return p.where + " " + p.place;
}

}  // namespace

TEST(Failures, AnEndWithinTheRadiusEitherSideOfAJunctionIsAtIt) {
  EXPECT_EQ(where_at(4.0), "junction flat>stairs-up");
  EXPECT_EQ(where_at(2.5), "junction flat>stairs-up");  // 1.5 m before it: the bound is included
  EXPECT_EQ(where_at(5.5), "junction flat>stairs-up");  // and 1.5 m after it
  EXPECT_EQ(where_at(2.49), "segment flat");
  EXPECT_EQ(where_at(5.51), "segment stairs-up");
  EXPECT_EQ(where_at(7.0), "segment stairs-up");        // 3 m from both junctions
  EXPECT_EQ(where_at(9.9), "junction stairs-up>slope-down");
  EXPECT_EQ(where_at(11.0), "junction stairs-up>slope-down");  // as near both: the first
  EXPECT_EQ(where_at(11.01), "junction slope-down>rough-up");
  EXPECT_EQ(where_at(13.5), "junction slope-down>rough-up");
  EXPECT_EQ(where_at(16.0), "segment rough-up");
}

TEST(Failures, EndsBeforeTheFirstSegmentOrPastTheLastAreOnTheStrips) {
  EXPECT_EQ(where_at(0.5), "spawn spawn");
  EXPECT_EQ(where_at(-3.0), "spawn spawn");  // fell off behind the strip
  EXPECT_EQ(where_at(1.0), "segment flat");
  EXPECT_EQ(where_at(19.99), "segment rough-up");
  EXPECT_EQ(where_at(20.0), "end end");
  EXPECT_EQ(where_at(25.0), "end end");
  EXPECT_EQ(where_at(0.5, 4.0), "junction flat>stairs-up");  // a wider radius reaches back onto the strip
  EXPECT_EQ(where_at(4.0, 0.0), "junction flat>stairs-up");  // radius 0: only an end exactly on it
  EXPECT_EQ(where_at(4.001, 0.0), "segment stairs-up");
}

TEST(Failures, LayoutsComeFromTheSegmentRecordsOfEachTile) {
  terrain::TerrainSet grid;
  grid.mode = "courses";
  grid.rows = 1;
  grid.cols = 2;
  grid.pieces = course_at(0, 0, 0);
  for (const terrain::Piece& p : course_at(30, 0, 1)) grid.pieces.push_back(p);
  const std::vector<metrics::CourseLayout> layouts = metrics::course_layouts(grid, "g.mp");
  ASSERT_EQ(layouts.size(), 2u);
  ASSERT_EQ(layouts[1].size(), 4u);
  EXPECT_EQ(layouts[1][1].x0, 34.0);
  EXPECT_EQ(layouts[1][1].kind, "stairs-up");
  EXPECT_EQ(metrics::place_on(layouts[1], 35.5, 1.5).place, "flat>stairs-up");
  EXPECT_EQ(metrics::place_on(layouts[1], 5.5, 1.5).place, "spawn");  // tile 0's junction, before tile 1's course

  // A course terrain-gen made: the spawn strip from 0 to 1 m, then the segments at their lengths.
  terrain::CourseSpec spec = terrain::parse_course("flat@3,stairs-up:2@4,slope-down:3@5");
  const terrain::LevelTable levels = terrain::read_levels(std::string(WHEELY_SOURCE_DIR) + "/share/terrains/levels.csv");
  const std::vector<metrics::CourseLayout> made = metrics::course_layouts(terrain::generate_course(spec, levels), "m.mp");
  ASSERT_EQ(made.size(), 1u);
  ASSERT_EQ(made[0].size(), 3u);
  EXPECT_EQ(made[0][0].x0, 1.0);
  EXPECT_EQ(made[0][1].x0, 4.0);
  EXPECT_EQ(made[0][2].x0, 8.0);
  EXPECT_EQ(made[0][2].x1, 13.0);
  EXPECT_EQ(made[0][2].kind, "slope-down");

  terrain::TerrainSet tiles;
  tiles.mode = "grid";
  EXPECT_EQ(test::error_of([&] { metrics::course_layouts(tiles, "t.mp"); }),
            "t.mp: a grid of tiles (mode 'grid') has no course segments: expected a course (terrain-gen --course) or a "
            "grid of courses (terrain-gen --random-courses)");
}

TEST(Failures, TheTableCountsEachControllersFailuresByPlace) {
  const std::vector<metrics::CourseLayout> layouts = metrics::course_layouts(one_course(), "c.mp");
  const std::vector<metrics::FailedEpisode> failed{
      {"gate", 0, 4.5, true, false},   {"gate", 0, 9.0, true, false},   {"gate", 0, 5.0, false, true},
      {"mixture", 0, 0.5, false, true}, {"gate", 0, 16.0, true, false}, {"mixture", 0, 11.5, true, false},
      {"mixture", 0, 13.0, true, false}};
  const metrics::Table t = metrics::failures_table(failed, layouts, 1.5);
  EXPECT_EQ(t.render(metrics::Format::Csv),
            "controller,where,place,failures,falls,timeouts,share\n"
            "gate,junction,flat>stairs-up,2,1,1,0.5\n"
            "gate,segment,rough-up,1,1,0,0.25\n"  // as many as the next: by name
            "gate,junction,stairs-up>slope-down,1,1,0,0.25\n"
            "mixture,junction,slope-down>rough-up,2,2,0,0.6666666667\n"
            "mixture,spawn,spawn,1,0,1,0.3333333333\n");
  EXPECT_EQ(test::error_of([&] { metrics::failures_table({{"gate", 3, 1.0, false, false}}, layouts, 1.5); }),
            "episode on tile 3: the terrain has 1 course tiles");
}

namespace {

// A rollout stream of episode records on tile 0 of a course, ending at these x (failures but the successes given).
std::string rollout_on(const std::string& name, const std::string& course, const std::vector<double>& ends,
                       size_t successes = 0) {
  io::StreamHeader h;
  h.format = metrics::kRolloutFormat;
  h.version_minor = 3;  // 1.3: the stream ends with the end record
  h.producer = "failures_test";
  h.extra.put("controller", "gate");
  const std::string path = test::temp_dir("failures") + "/" + name;
  io::Writer w(path);
  w.write_header(h);
  for (size_t i = 0; i < ends.size(); ++i) {
    io::Map e;
    e.put("kind", "episode").put("episode", static_cast<int>(i)).put("terrain", "course").put("direction", "none");
    e.put("level", 1).put("tile", 0).put("course", course).put("success", i < successes).put("fell", i % 2 == 1);
    e.put("timeout", i >= successes && i % 2 == 0).put("duration", 3.0).put("distance_covered", 2.0);
    e.put("final_distance", 0.1).put("mean_speed", 0.6).put("max_speed", 1.0).put("energy", 1.0).put("mean_torque", 0.3);
    e.put("final_pos", std::vector<double>{ends[i], 3.0, 0.2});
    w.write(e);
  }
  w.commit();
  return path;
}

// The course "flat@3,stairs-up:2@4,slope-down:3@5" as terrain-gen writes it: junctions at x = 4 and 8.
std::string course_file(const std::string& spec) {
  const terrain::LevelTable levels = terrain::read_levels(std::string(WHEELY_SOURCE_DIR) + "/share/terrains/levels.csv");
  terrain::CourseSpec c = terrain::parse_course(spec);
  const std::string path = test::temp_dir("failures") + "/course.mp";
  io::Writer w(path);
  terrain::write_terrain(w, terrain::generate_course(c, levels), "failures_test", io::Map{});
  w.commit();
  return path;
}

}  // namespace

TEST(Failures, TheReportPlacesEachFailedEpisodeOfARolloutOnItsCourse) {
  const std::string spec = "flat@3,stairs-up:2@4,slope-down:3@5";
  metrics::ReportOptions o;
  o.terrain = course_file(spec);
  o.format = "csv";
  // Two successes (not counted), then ends at 0.5 (spawn strip), 2.6 and 9.5 (junctions, 1.4 and 1.5 m away), 6.0 (on the stairs), 13.5.
  o.inputs = {rollout_on("run.mp", spec, {3.0, 13.0, 0.5, 2.6, 9.5, 6.0, 13.5}, 2)};
  EXPECT_EQ(metrics::report_failures(o),
            "controller,where,place,failures,falls,timeouts,share\n"
            "gate,end,end,1,0,1,0.2\n"  // one each: by name
            "gate,junction,flat>stairs-up,1,1,0,0.2\n"
            "gate,spawn,spawn,1,0,1,0.2\n"
            "gate,segment,stairs-up,1,1,0,0.2\n"
            "gate,junction,stairs-up>slope-down,1,0,1,0.2\n");
  o.radius = 0.5;  // 2.6 is now on the flat and 9.5 on the slope
  EXPECT_NE(metrics::report_failures(o).find("gate,segment,flat,1,1,0,0.2\n"), std::string::npos);

  // Episodes of another course, a grid without courses and an end that is not a number are refused by name.
  o.inputs = {rollout_on("other.mp", "flat@3,stairs-up:2@5", {2.0})};
  std::string e = test::error_of([&] { metrics::report_failures(o); });
  EXPECT_NE(e.find("field 'course': expected tile 0's course in " + o.terrain + ", '" + spec +
                   "', got 'flat@3,stairs-up:2@5' (the episodes ran on another terrain)"),
            std::string::npos)
      << e;
  o.inputs = {rollout_on("nan.mp", spec, {NAN})};
  e = test::error_of([&] { metrics::report_failures(o); });
  EXPECT_NE(e.find("field 'final_pos': expected finite numbers"), std::string::npos) << e;
  o.terrain = "";
  EXPECT_NE(test::error_of<BadValue>([&] { metrics::report_failures(o); }).find("failures needs the courses"),
            std::string::npos);
  std::filesystem::remove_all(test::temp_dir("failures"));
}
