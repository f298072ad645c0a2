// Environments stepped together (lib/task/vec_env): the curriculum promotes, demotes and wraps, one per grid (a grid
// of courses beside a kind's grid too), a saved state continues exactly, and how far a robot is onto the kind under it.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "app/cli.hpp"
#include "io/record.hpp"
#include "task/vec_env.hpp"
#include "task_test_util.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::task;
using task_test::grid_of;
using task_test::quiet_task;

TEST(TaskCurriculum, PromotesOnSuccessAndWrapsBelowTheTop) {
  TaskConfig c = quiet_task();
  c.initial_levels = 1;
  auto ts = grid_of(3, 0.0);  // goal under the spawn line (y = 5 only): every episode succeeds at once
  for (auto& p : ts->pieces) {
    p.spawn.min[1] = p.spawn.max[1] = 5;
    p.spawn.margin = 0;
  }
  VecEnv venv(wh::test::wheely(), sim::SimConfig{}, c, ts, 2, 7);
  venv.reset_all();
  EXPECT_EQ(venv.level_of(0), 1);
  float zero[2 * kActionSize] = {};
  venv.step(zero);
  ASSERT_EQ(venv.finished().size(), 2u);
  EXPECT_EQ(venv.level_of(0), 2);
  venv.step(zero);
  EXPECT_EQ(venv.level_of(0), 3);
  venv.step(zero);  // success on the top level: back to a random lower level
  EXPECT_LT(venv.level_of(0), 3);
  EXPECT_GE(venv.level_of(0), 1);
}

TEST(TaskCurriculum, DemotesWhenLessThanHalfTheWayCovered) {
  TaskConfig c = quiet_task();
  c.initial_levels = 3;
  c.episode_length_s = 0.1;  // time-out long before covering half of 9 m
  VecEnv venv(wh::test::wheely(), sim::SimConfig{}, c, grid_of(3, 9.0), 3, 7);
  venv.reset_all();
  EXPECT_EQ(venv.level_of(2), 3);
  float zero[3 * kActionSize] = {};
  for (int i = 0; i < 5; ++i) venv.step(zero);
  EXPECT_EQ(venv.finished().size(), 3u);
  EXPECT_EQ(venv.level_of(2), 2);
  EXPECT_EQ(venv.level_of(0), 1);  // already at the bottom: stays
}

namespace {
// Four robots over two grids with two initial levels: on grid A every episode succeeds at once, on grid B every one
// times out far from the goal. Robots 0 and 2 on A start on levels 1 and 2 and are promoted; 1 and 3 on B are
// demoted to B's first row and kept there; A's robots stay inside its `rows_a` rows.
void expect_first_grid_promoted_second_demoted(VecEnv& venv, int rows_a) {
  venv.reset_all();
  EXPECT_EQ(venv.level_of(0), 1);
  EXPECT_EQ(venv.level_of(2), 2);
  EXPECT_EQ(venv.level_of(3), 2);
  float zero[4 * kActionSize] = {};
  venv.step(zero);  // A succeeds at once
  for (const Finished& f : venv.finished())
    if (venv.grid_of(f.env) == 0) EXPECT_EQ(f.reason, EndReason::Success);
  EXPECT_EQ(venv.level_of(0), 2);
  EXPECT_EQ(venv.level_of(2), 3);
  EXPECT_DOUBLE_EQ(venv.mean_level_of_grid(0), 2.5);
  for (int i = 0; i < 5; ++i) venv.step(zero);  // B times out: demoted to its first row and kept there
  EXPECT_EQ(venv.level_of(1), 1);
  EXPECT_EQ(venv.level_of(3), 1);
  for (int i : {0, 2}) {
    EXPECT_GE(venv.level_of(i), 1);
    EXPECT_LE(venv.level_of(i), rows_a);
  }
}
}  // namespace

TEST(TaskCurriculum, SeveralGridsKeepOneCurriculumEach) {
  // Grid A: every episode succeeds at once (promotion); grid B: every episode times out far from the goal
  // (demotion). Robot i trains on grid i % 2, and each moves over its own grid's rows only.
  TaskConfig c = quiet_task();
  c.initial_levels = 2;
  c.episode_length_s = 0.1;
  auto a = grid_of(4, 0.0);
  for (auto& p : a->pieces) {
    p.spawn.min[1] = p.spawn.max[1] = 5;
    p.spawn.margin = 0;
  }
  auto b = grid_of(2, 9.0);
  VecEnv venv(wh::test::wheely(), sim::SimConfig{}, c, std::vector<std::shared_ptr<const terrain::TerrainSet>>{a, b}, 4, 7);
  ASSERT_EQ(venv.grid_count(), 2);
  EXPECT_EQ(venv.grid_of(0), 0);
  EXPECT_EQ(venv.grid_of(3), 1);
  expect_first_grid_promoted_second_demoted(venv, 4);
}

TEST(TaskCurriculum, ACourseGridBesideAKindsGridPromotesByCourseSuccessOverItsOwnRows) {
  // Grid A: random mixed courses (rows at levels 1-3), each robot started on its course's goal, so every episode
  // succeeds at once; grid B: a kind's grid where every episode times out far from the goal. Course success
  // promotes over A's rows, B's robots are demoted over B's, and each robot's level is its course's row level.
  TaskConfig c = quiet_task();
  c.initial_levels = 2;
  c.episode_length_s = 0.1;
  terrain::CourseGridSpec spec;
  spec.rows = 3;
  spec.cols = 2;
  spec.segments = 2;
  spec.kinds = {{terrain::Type::Flat, terrain::Direction::None}, {terrain::Type::Slope, terrain::Direction::Up}};
  spec.seed = 5;
  auto courses = std::make_shared<terrain::TerrainSet>(
      terrain::generate_course_grid(spec, terrain::read_levels(app::share_path("terrains/levels.csv"))));
  ASSERT_EQ(courses->mode, "courses");
  std::vector<bool> started(static_cast<size_t>(courses->tile_count()), false);
  for (terrain::Piece& start : courses->pieces) {  // each tile's first piece is its spawn segment
    const int t = courses->tile_of(start);
    if (started[static_cast<size_t>(t)]) continue;
    started[static_cast<size_t>(t)] = true;
    start.spawn.min = start.spawn.max = {start.goal.center[0], start.goal.center[1]};
    start.spawn.z = start.goal.center[2];
    start.spawn.margin = 0;
    EXPECT_EQ(start.level, 1 + t / spec.cols);  // the course's row is its level
  }
  VecEnv venv(wh::test::wheely(), sim::SimConfig{}, c,
              std::vector<std::shared_ptr<const terrain::TerrainSet>>{courses, grid_of(2, 9.0)}, 4, 7);
  ASSERT_EQ(venv.grid_count(), 2);
  expect_first_grid_promoted_second_demoted(venv, 3);
}

TEST(TaskVecEnv, ASavedStateContinuesExactly) {
  TaskConfig c = quiet_task();
  c.initial_levels = 2;
  auto ts = grid_of(2, 3.0);
  VecEnv a(wh::test::wheely(), sim::SimConfig{}, c, ts, 2, 11);
  a.reset_all();
  std::vector<float> act(2 * kActionSize, 0.f);
  for (int k = 0; k < kActionSize; ++k) act[static_cast<size_t>(k)] = 0.3f;  // env 0 bends, env 1 holds
  for (int i = 0; i < 3; ++i) a.step(act.data());
  const std::string bytes = a.save_state().bytes();
  VecEnv b(wh::test::wheely(), sim::SimConfig{}, c, ts, 2, 99);
  b.reset_all();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  b.load_state(io::Fields(oh.get(), "ckpt: envs"));
  EXPECT_EQ(b.level_of(0), a.level_of(0));
  EXPECT_EQ(b.level_of(1), a.level_of(1));
  for (int i = 0; i < 3; ++i) {
    a.step(act.data());
    b.step(act.data());
  }
  EXPECT_EQ(0, std::memcmp(a.observations(), b.observations(), 2 * kObsSize * sizeof(float)));
  EXPECT_EQ(a.rewards()[0], b.rewards()[0]);
  EXPECT_EQ(a.rewards()[1], b.rewards()[1]);
}

TEST(TaskVecEnv, OntoKindIsWhetherTheGroundThatFarBehindIsOfTheKindUnderTheRobot) {
  // A course (a grid of one) of a flat segment (x 0-4) and a stairs-up one (x 4-10), the robot spawned at x 4.3, on the stairs:
  // 0.2 m behind it is stairs too, 0.5 m behind is the flat segment. On a tile, its spawn strip counts as no kind.
  auto course = std::make_shared<terrain::TerrainSet>();
  course->mode = "courses";  // a grid of one course
  course->rows = course->cols = 1;
  terrain::Piece flat = task_test::flat_tile(0, 8.0), stairs = task_test::flat_tile(4, 4.0);
  flat.kind = stairs.kind = "segment";
  flat.max[0] = 4;
  stairs.index = 1;
  stairs.type = terrain::Type::Stairs;
  stairs.direction = terrain::Direction::Up;
  flat.spawn.min = {4.3, 5};
  flat.spawn.max = {4.3, 5};
  flat.spawn.margin = 0;
  course->pieces = {flat, stairs};
  VecEnv on_course(wh::test::wheely(), sim::SimConfig{}, quiet_task(), course, 1, 3);
  on_course.reset_all();
  ASSERT_EQ(on_course.kind_under(0), (terrain::Kind{terrain::Type::Stairs, terrain::Direction::Up}));
  EXPECT_TRUE(on_course.onto_kind(0, 0.2));
  EXPECT_FALSE(on_course.onto_kind(0, 0.5));
  auto grid = grid_of(1, 3.0);  // spawn strip x 0-1, the robot at 0.3-0.7
  VecEnv on_tile(wh::test::wheely(), sim::SimConfig{}, quiet_task(), grid, 1, 3);
  on_tile.reset_all();
  EXPECT_FALSE(on_tile.onto_kind(0, 0.0));
  EXPECT_TRUE(on_tile.onto_kind(0, -1.0));  // the point 1 m ahead is past the strip
}
