// The goal-reaching task: heading maths, observations, terminations, rewards and the curriculum.
#include <gtest/gtest.h>

#include <cmath>

#include "io/cli.hpp"
#include "robot/model.hpp"
#include "task/goal_env.hpp"
#include "task/vec_env.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::task;

namespace {

// A flat 10 m tile at (x0, 0) whose goal sits `goal_dx` ahead of the spawn strip's centre line.
terrain::Piece flat_tile(double x0, double goal_dx, int level = 1) {
  terrain::Piece p;
  p.index = 0;
  p.origin = {x0, 0, 0};
  p.min = {x0, 0};
  p.max = {x0 + 10, 10};
  p.level = level;
  p.boxes.push_back({{x0 + 5, 5, -0.5}, {10, 10, 1}});
  p.spawn.min = {x0, 0};
  p.spawn.max = {x0 + 1, 10};
  p.spawn.z = 0;
  p.goal.center = {x0 + 0.5 + goal_dx, 5, 0};
  return p;
}

// A flat tile whose spawn strip is a single point, under the goal: the first step reaches it.
terrain::Piece tile_under_goal() {
  terrain::Piece p = flat_tile(0, 0.0);
  p.spawn.min = {0, 5};
  p.spawn.max = {1, 5};
  p.spawn.margin = 0;
  return p;
}

std::shared_ptr<terrain::TerrainSet> grid_of(int rows, double goal_dx) {
  auto ts = std::make_shared<terrain::TerrainSet>();
  ts->mode = "grid";
  ts->rows = rows;
  ts->cols = 1;
  for (int r = 0; r < rows; ++r) {
    terrain::Piece p = flat_tile(20.0 * r, goal_dx, r + 1);
    p.index = r;
    p.row = r;
    ts->pieces.push_back(p);
  }
  return ts;
}

TaskConfig quiet_task() {
  TaskConfig c;
  c.randomize_friction = false;
  c.randomize_base_mass = false;
  c.random_start_time = false;
  return c;
}

}  // namespace

TEST(TaskMath, YawAndWrap) {
  double a = 0.7;
  std::array<double, 4> q{std::cos(a / 2), 0, 0, std::sin(a / 2)};
  EXPECT_NEAR(yaw_of(q), a, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(0.25), 0.25, 1e-15);
}

TEST(TaskObservation, BlindLayoutAtSpawn) {
  EXPECT_EQ(std::string(observation_names()[50]), "cmd_reached");
  EXPECT_EQ(std::string(observation_names()[51]), "cmd_heading_error");
  GoalEnv env(wh::test::wheely(), sim::SimConfig{}, quiet_task(), 3);
  terrain::Piece tile = flat_tile(0, 9.0);
  env.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  float zero[kActionSize] = {};
  for (int i = 0; i < 25; ++i) env.step(zero);  // settle on the wheels
  const float* o = env.observation();
  EXPECT_NEAR(o[5], -1.0, 0.05);  // projected gravity z: level
  EXPECT_EQ(o[50], 0.0f);         // not reached, 9 m away
  // Spawned facing +x on the strip's centre line, the goal is at most ~atan(4.7/9) to the side.
  EXPECT_LT(std::fabs(o[51]), 0.5f);
  EXPECT_NEAR(env.goal_distance(), std::hypot(9.0, env.world().state().base_pos[1] - 5.0), 0.05);
}

TEST(TaskTermination, SuccessPaysBonusWithoutPenalty) {
  TaskConfig c = quiet_task();
  GoalEnv env(wh::test::wheely(), sim::SimConfig{}, c, 1);
  const terrain::Piece tile = tile_under_goal();
  env.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  float zero[kActionSize] = {};
  StepResult r = env.step(zero);
  ASSERT_TRUE(r.done);
  EXPECT_EQ(r.reason, EndReason::Success);
  EXPECT_FALSE(r.timeout);
  EXPECT_DOUBLE_EQ(r.terms[kSuccess], c.scale[kSuccess]);
  EXPECT_EQ(r.terms[kTermination], 0.0);
  EXPECT_GT(r.terms[kPosition], 0.0);
  EXPECT_TRUE(env.episode().success);
}

// Reaching the goal in the step the robot counts as fallen ends the episode as a success, and the
// episode's record says so: a success, not also a fall (the evaluation's fall counts read that record).
TEST(TaskTermination, SuccessInTheStepOfAFallIsNotAFall) {
  TaskConfig c = quiet_task();
  c.fall_below = -5.0;  // a base less than 5 m above the lowest ground has "fallen off": every step is a fall
  GoalEnv env(wh::test::wheely(), sim::SimConfig{}, c, 1);
  const terrain::Piece tile = tile_under_goal();
  env.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  float zero[kActionSize] = {};
  StepResult r = env.step(zero);
  ASSERT_TRUE(r.done);
  EXPECT_EQ(r.reason, EndReason::Success);
  EXPECT_EQ(r.terms[kTermination], 0.0);
  EXPECT_TRUE(env.episode().success);
  EXPECT_FALSE(env.episode().fell);
  // The same robot away from the goal: that alone ends it as a fall.
  terrain::Piece far = flat_tile(0, 9.0);
  env.reset(far, sim::Ground::from_piece(far, 2.0), 1);
  r = env.step(zero);
  ASSERT_TRUE(r.done);
  EXPECT_EQ(r.reason, EndReason::Fall);
  EXPECT_TRUE(env.episode().fell);
}

TEST(TaskTermination, TimeoutIsNotAFall) {
  TaskConfig c = quiet_task();
  c.episode_length_s = 0.2;  // 10 control steps
  GoalEnv env(wh::test::wheely(), sim::SimConfig{}, c, 1);
  terrain::Piece tile = flat_tile(0, 9.0);
  env.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  float zero[kActionSize] = {};
  StepResult r;
  int steps = 0;
  while (!r.done && steps < 100) {
    r = env.step(zero);
    ++steps;
  }
  EXPECT_EQ(steps, 10);
  EXPECT_TRUE(r.timeout);
  EXPECT_EQ(r.reason, EndReason::Timeout);
  EXPECT_EQ(r.terms[kTermination], 0.0);
  EXPECT_LT(r.terms[kProximity], 0.0);  // ~9 m away
}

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
  venv.reset_all();
  // Robots 0, 2 on grid A start on levels 1, 2; robots 1, 3 on grid B on levels 1, 2.
  EXPECT_EQ(venv.level_of(0), 1);
  EXPECT_EQ(venv.level_of(2), 2);
  EXPECT_EQ(venv.level_of(3), 2);
  float zero[4 * kActionSize] = {};
  venv.step(zero);  // A succeeds at once
  EXPECT_EQ(venv.level_of(0), 2);
  EXPECT_EQ(venv.level_of(2), 3);
  EXPECT_DOUBLE_EQ(venv.mean_level_of_grid(0), 2.5);
  for (int i = 0; i < 5; ++i) venv.step(zero);  // B times out: demoted to its first row and kept there
  EXPECT_EQ(venv.level_of(1), 1);
  EXPECT_EQ(venv.level_of(3), 1);
  EXPECT_LE(venv.level_of(0), 4);  // A's robots stay inside A's four rows
}
