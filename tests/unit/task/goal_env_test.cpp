// The goal-reaching task (lib/task/goal_env): heading maths, observations, terminations and rewards; the real
// robot's errors each episode draws (TaskConfig::hardware) and the noise it reads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include <ode/ode.h>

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

namespace {

// An environment on a flat 10 m tile, reset once.
struct OnFlat {
  terrain::Piece tile = flat_tile(0, 9.0);
  std::unique_ptr<GoalEnv> env;
  OnFlat(const TaskConfig& c, uint64_t seed, const sim::SimConfig& s = sim::SimConfig{}) {
    env = std::make_unique<GoalEnv>(wh::test::wheely(), s, c, seed);
    env->reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  }
};

TaskConfig every_hardware_error() {
  TaskConfig c = quiet_task();
  c.hardware.latency_min = 0.005;
  c.hardware.latency_max = 0.02;
  c.hardware.action_lag_max = 0.5;
  c.hardware.imu_gyro_bias = 0.1;
  c.hardware.imu_tilt_bias = 0.05;
  c.hardware.motor_strength_error = 0.15;
  c.hardware.kp_error = 0.15;
  c.hardware.kd_error = 0.15;
  c.hardware.joint_friction_max = 0.1;
  c.hardware.joint_damping_max = 0.01;
  return c;
}

}  // namespace

TEST(TaskHardware, EachEpisodeDrawsItsErrorsWithinTheirRangesFromTheEnvironmentsSeed) {
  const TaskConfig c = every_hardware_error();
  OnFlat a(c, 5), b(c, 5), other(c, 6);
  std::array<bool, 4 + 1> delays_seen{};
  for (int e = 0; e < 40; ++e) {
    const sim::ActuatorErrors& x = a.env->world().actuator_errors();
    EXPECT_EQ(x.strength, b.env->world().actuator_errors().strength) << "the same seed draws the same errors";
    ASSERT_GE(x.delay_steps, 1);  // 5 to 20 ms at the 5 ms physics step: 1 to 4 steps
    ASSERT_LE(x.delay_steps, 4);
    delays_seen[static_cast<size_t>(x.delay_steps)] = true;
    EXPECT_GE(x.lag, 0.0);
    EXPECT_LE(x.lag, 0.5);
    ASSERT_EQ(x.strength.size(), 16u);
    for (size_t k = 0; k < 16; ++k) {
      EXPECT_GE(x.strength[k], 0.85);
      EXPECT_LE(x.strength[k], 1.15);
      EXPECT_GE(x.kp_scale[k], 0.85);
      EXPECT_LE(x.kd_scale[k], 1.15);
      EXPECT_GE(x.coulomb[k], 0.0);
      EXPECT_LE(x.coulomb[k], 0.1);
      EXPECT_LE(x.viscous[k], 0.01);
    }
    a.env->reset(a.tile, sim::Ground::from_piece(a.tile, 2.0), 1);
    b.env->reset(b.tile, sim::Ground::from_piece(b.tile, 2.0), 1);
  }
  EXPECT_TRUE(delays_seen[1] && delays_seen[2] && delays_seen[3] && delays_seen[4]);
  EXPECT_NE(a.env->world().actuator_errors().strength, other.env->world().actuator_errors().strength);
}

TEST(TaskHardware, ErrorsAreDrawnAfterTheSpawnSoAnEpisodeStartsWhereItWouldWithout) {
  OnFlat with(every_hardware_error(), 8), without(quiet_task(), 8);
  EXPECT_EQ(with.env->world().state().base_pos, without.env->world().state().base_pos);
  EXPECT_FALSE(without.env->world().actuator_errors().any());
}

TEST(TaskHardware, ALatencyOfExactlyTwentyMillisecondsIsFourPhysicsSteps) {
  TaskConfig c = quiet_task();
  c.hardware.latency_min = c.hardware.latency_max = 0.02;
  OnFlat a(c, 1);
  EXPECT_EQ(a.env->world().actuator_errors().delay_steps, 4);
  sim::SimConfig fine;
  fine.dt = 0.001;
  fine.decimation = 20;
  OnFlat b(c, 1, fine);
  EXPECT_EQ(b.env->world().actuator_errors().delay_steps, 20);
}

TEST(TaskHardware, TheImuReadsItsBiasAtRestAndGravityTurnedByItsMount) {
  TaskConfig c = quiet_task();
  c.hardware.imu_gyro_bias = 0.2;
  c.hardware.imu_tilt_bias = 0.1;
  OnFlat biased(c, 4), clean(quiet_task(), 4);
  const float *o = biased.env->observation(), *r = clean.env->observation();
  // At rest: the gyro reads its bias alone (times the observation scale), within the draw's range.
  double bias_sum = 0;
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(r[kObsAngVel + a], 0.0f);
    EXPECT_LE(std::fabs(o[kObsAngVel + a]), 0.2 * c.obs_scale_ang_vel + 1e-7);
    bias_sum += std::fabs(o[kObsAngVel + a]);
  }
  EXPECT_GT(bias_sum, 0.0);
  // Gravity still reads one g, turned from the true one by the mount's roll and pitch (at most 0.1 rad each).
  double norm = 0, dot = 0;
  for (int a = 0; a < 3; ++a) {
    norm += o[kObsGravity + a] * o[kObsGravity + a];
    dot += o[kObsGravity + a] * r[kObsGravity + a];
  }
  EXPECT_NEAR(norm, 1.0, 1e-6);
  const double angle = std::acos(std::min(1.0, dot));
  EXPECT_GT(angle, 0.0);
  EXPECT_LE(angle, std::acos(std::cos(0.1) * std::cos(0.1)) + 1e-6);
  // The true state the task ends episodes on is untouched.
  EXPECT_EQ(biased.env->world().state().projected_gravity, clean.env->world().state().projected_gravity);
}

TEST(TaskHardware, GaussianObservationNoiseHasTheGroupsStandardDeviation) {
  TaskConfig c = quiet_task();
  c.obs_noise = true;
  c.obs_noise_gaussian = true;
  c.noise_level = 2.0;
  TaskConfig u = c;
  u.obs_noise_gaussian = false;
  OnFlat noisy(c, 2), uniform(u, 2), clean(quiet_task(), 2);
  // At spawn every joint sits at its default pose, so dof_pos reads the noise alone: 12 channels a reset.
  double sum = 0, sum2 = 0, widest_uniform = 0;
  int n = 0;
  for (int e = 0; e < 300; ++e) {
    for (int k = 0; k < kLegJoints; ++k) {
      const double x = noisy.env->observation()[kObsDofPos + k] - clean.env->observation()[kObsDofPos + k];
      sum += x;
      sum2 += x * x;
      ++n;
      widest_uniform = std::max(widest_uniform, std::fabs(static_cast<double>(uniform.env->observation()[kObsDofPos + k] -
                                                                             clean.env->observation()[kObsDofPos + k])));
    }
    noisy.env->reset(noisy.tile, sim::Ground::from_piece(noisy.tile, 2.0), 1);
    uniform.env->reset(uniform.tile, sim::Ground::from_piece(uniform.tile, 2.0), 1);
  }
  const double sd = c.noise_level * c.noise_dof_pos * c.obs_scale_dof_pos;  // 0.02 rad
  EXPECT_NEAR(sum / n, 0.0, 4 * sd / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), sd, 0.05 * sd);
  EXPECT_LE(widest_uniform, sd * (1 + 1e-5)) << "uniform noise stays within level x scale";
  EXPECT_GT(widest_uniform, 0.9 * sd);
}

TEST(TaskHardware, ASavedEpisodeWithEveryErrorContinuesExactly) {
  TaskConfig c = every_hardware_error();
  c.obs_noise = c.obs_noise_gaussian = true;
  c.push_robots = true;
  c.push_interval_s = 0.1;
  OnFlat a(c, 3);
  float act[kActionSize];
  for (int k = 0; k < kActionSize; ++k) act[k] = 0.2f * static_cast<float>(k % 3) - 0.2f;
  for (int i = 0; i < 7; ++i) a.env->step(act);
  const std::string bytes = a.env->save_state().bytes();
  OnFlat b(c, 77);
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  b.env->load_state(io::Fields(oh.get(), "ckpt: env"), b.tile, sim::Ground::from_piece(b.tile, 2.0));
  for (int i = 0; i < 20; ++i) {
    const StepResult ra = a.env->step(act), rb = b.env->step(act);
    ASSERT_EQ(ra.reward, rb.reward) << i;
    ASSERT_EQ(0, std::memcmp(a.env->observation(), b.env->observation(), kObsSize * sizeof(float))) << i;
  }
  EXPECT_EQ(a.env->save_state().bytes(), b.env->save_state().bytes());
}

TEST(TaskHardware, NoHardwareErrorsLeaveTheEpisodeAsItWasBitForBit) {
  // Every hardware setting at 0, given explicitly, runs the same episode as the defaults: no draw is made.
  TaskConfig zero = quiet_task();
  zero.hardware = TaskConfig::Hardware{};
  zero.hardware.latency_min = 0;
  ASSERT_FALSE(zero.hardware.any());
  OnFlat a(quiet_task(), 12), b(zero, 12);
  float act[kActionSize];
  for (int k = 0; k < kActionSize; ++k) act[k] = 0.1f * static_cast<float>(k % 5) - 0.2f;
  for (int i = 0; i < 30; ++i) {
    a.env->step(act);
    b.env->step(act);
  }
  EXPECT_EQ(a.env->save_state().bytes(), b.env->save_state().bytes());
}

TEST(TaskHardware, ImpulsePushesComeEveryIntervalAndChangeTheMomentumByTheMassTimesADrawWithinTheBound) {
  TaskConfig c = quiet_task();
  c.push_robots = c.push_impulse = true;
  c.push_interval_s = 0.1;  // every 5 control steps
  c.push_max_vel = 0.5;
  sim::SimConfig s;
  s.friction = 0;  // on frictionless flat ground nothing but the pushes changes the robot's horizontal momentum
  OnFlat a(c, 9, s);
  const sim::World& w = a.env->world();
  double mass = 0;
  for (const robot::Body& b : w.model().bodies) mass += b.mass;
  auto momentum = [&] {
    std::array<double, 2> p{};
    for (size_t i = 0; i < w.model().bodies.size(); ++i) {
      if (!w.body(i)) continue;
      const dReal* v = dBodyGetLinearVel(w.body(i));
      for (int k = 0; k < 2; ++k) p[k] += w.model().bodies[i].mass * v[k];
    }
    return p;
  };
  float zero[kActionSize] = {};
  std::array<double, 2> before = momentum();
  int pushes = 0;
  for (int call = 1; call <= 17; ++call) {
    a.env->step(zero);
    const std::array<double, 2> after = momentum();
    const double dvx = (after[0] - before[0]) / mass, dvy = (after[1] - before[1]) / mass;
    if (call > 1 && (call - 1) % 5 == 0) {  // the step that starts with 5, 10, 15 steps behind it
      EXPECT_GT(std::hypot(dvx, dvy), 1e-6) << call;
      EXPECT_LE(std::fabs(dvx), 0.5 + 1e-9) << call;
      EXPECT_LE(std::fabs(dvy), 0.5 + 1e-9) << call;
      ++pushes;
    } else {
      EXPECT_NEAR(dvx, 0.0, 1e-9) << call;
      EXPECT_NEAR(dvy, 0.0, 1e-9) << call;
    }
    before = after;
  }
  EXPECT_EQ(pushes, 3);
}
