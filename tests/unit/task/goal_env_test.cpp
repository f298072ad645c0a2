// The goal-reaching task (lib/task/goal_env): heading maths, observations, terminations and rewards.
#include <gtest/gtest.h>

#include <cmath>

#include "app/cli.hpp"
#include "robot/model.hpp"
#include "task/goal_env.hpp"
#include "task/vec_env.hpp"
#include "task_test_util.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::task;

using task_test::flat_tile;
using task_test::grid_of;
using task_test::quiet_task;
using task_test::tile_under_goal;

TEST(TaskMath, YawAndWrap) {
  double a = 0.7;
  std::array<double, 4> q{std::cos(a / 2), 0, 0, std::sin(a / 2)};
  EXPECT_NEAR(yaw_of(q), a, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(0.25), 0.25, 1e-15);
}

TEST(TaskObservation, BlindLayoutAtSpawn) {
  EXPECT_EQ(std::string(observation_names()[kObsReached]), "cmd_reached");
  EXPECT_EQ(std::string(observation_names()[kObsHeadingError]), "cmd_heading_error");
  GoalEnv env(wh::test::wheely(), sim::SimConfig{}, quiet_task(), 3);
  terrain::Piece tile = flat_tile(0, 9.0);
  env.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  float zero[kActionSize] = {};
  for (int i = 0; i < 25; ++i) env.step(zero);  // settle on the wheels
  const float* o = env.observation();
  EXPECT_NEAR(o[kObsGravity + 2], -1.0, 0.05);  // projected gravity z: level
  EXPECT_EQ(o[kObsReached], 0.0f);              // not reached, 9 m away
  // Spawned facing +x on the strip's centre line, the goal is at most ~atan(4.7/9) to the side.
  EXPECT_LT(std::fabs(o[kObsHeadingError]), 0.5f);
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
