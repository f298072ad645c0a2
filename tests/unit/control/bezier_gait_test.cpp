// The Bezier trot: the swing curve's geometry, the phase pattern, the joint targets, and walking in simulation.
#include <gtest/gtest.h>

#include <cmath>

#include "app/cli.hpp"
#include "control/bezier_gait.hpp"
#include "core/error.hpp"
#include "robot/wheely.hpp"
#include "sim/ground.hpp"
#include "sim/ode_runtime.hpp"
#include "task/goal_env.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::control;

namespace {

Setup bezier_setup() {
  Setup s;
  s.name = "bezier";
  s.model = wh::test::wheely();
  return s;
}

// Binomial-weighted sum of the control points (the Bernstein form), to check de Casteljau against.
std::array<double, 2> bernstein(const SwingCurve& p, double s) {
  std::array<double, 2> out{0, 0};
  const int n = kSwingPoints - 1;
  double binom = 1;
  for (int i = 0; i <= n; ++i) {
    const double w = binom * std::pow(s, i) * std::pow(1 - s, n - i);
    out[0] += w * p[i][0];
    out[1] += w * p[i][1];
    binom = binom * (n - i) / (i + 1);
  }
  return out;
}

// A flat 10 m tile whose goal is straight ahead of the spawn strip's centre (y = 5).
terrain::Piece flat_tile() {
  terrain::Piece p;
  p.origin = {0, 0, 0};
  p.min = {0, 0};
  p.max = {10, 10};
  p.boxes.push_back({{5, 5, -0.5}, {10, 10, 1}});
  p.spawn.min = {0, 4.9};
  p.spawn.max = {1, 5.1};
  p.spawn.margin = 0.05;
  p.goal.center = {9.5, 5, 0};
  return p;
}

}  // namespace

TEST(BezierCurve, DeCasteljauMatchesBernsteinAndTheApexIsTheStepHeight) {
  const SwingCurve c = swing_curve(0.05, 0.08, 0.02);
  for (double s = 0; s <= 1.0 + 1e-12; s += 0.05) {
    const auto a = bezier(c, s), b = bernstein(c, s);
    EXPECT_NEAR(a[0], b[0], 1e-15);
    EXPECT_NEAR(a[1], b[1], 1e-15);
  }
  const auto apex = bezier(c, 0.5);
  EXPECT_NEAR(apex[0], 0.0, 1e-15);
  EXPECT_NEAR(apex[1], 0.08, 1e-15);
  for (double s = 0; s <= 1.0; s += 0.01) EXPECT_LE(bezier(c, s)[1], 0.08 + 1e-15);
  // Lift-off first draws the wheel back, past its start, before it travels forward.
  EXPECT_LT(bezier(c, 0.1)[0], -0.025);
  EXPECT_GT(bezier(c, 0.9)[0], 0.025);
}

TEST(BezierCurve, FootPathIsClosedAndContinuous) {
  const double L = 0.05, H = 0.08, r = 0.02, duty = 0.8;
  const auto start = foot_offset(0.0, L, H, r, duty);
  EXPECT_DOUBLE_EQ(start[0], L / 2);  // stance starts ahead
  EXPECT_DOUBLE_EQ(start[1], 0.0);
  const auto lift = foot_offset(duty, L, H, r, duty);
  EXPECT_NEAR(lift[0], -L / 2, 1e-15);  // swing starts where stance ended
  EXPECT_NEAR(lift[1], 0.0, 1e-15);
  const auto land = foot_offset(1.0 - 1e-12, L, H, r, duty);
  EXPECT_NEAR(land[0], L / 2, 1e-9);  // and lands where stance starts
  EXPECT_NEAR(land[1], 0.0, 1e-9);
  // Stance is a straight line at constant speed L / (duty T) in phase.
  const auto mid = foot_offset(duty / 2, L, H, r, duty);
  EXPECT_NEAR(mid[0], 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(mid[1], 0.0);
  double prev_x = start[0], prev_z = start[1];
  for (double ph = 0.001; ph < 1.0; ph += 0.001) {
    const auto p = foot_offset(ph, L, H, r, duty);
    EXPECT_LT(std::hypot(p[0] - prev_x, p[1] - prev_z), 0.005) << ph;
    prev_x = p[0];
    prev_z = p[1];
  }
}

TEST(BezierGait, DiagonalPairsSwingHalfACycleApart) {
  BezierGait g(bezier_setup());
  for (double t : {0.0, 0.3, 0.77, 2.4}) {
    EXPECT_DOUBLE_EQ(g.phase(0, t), g.phase(3, t));  // FL with BR
    EXPECT_DOUBLE_EQ(g.phase(1, t), g.phase(2, t));  // FR with BL
    const double d = std::fmod(g.phase(1, t) - g.phase(0, t) + 1.0, 1.0);
    EXPECT_NEAR(d, 0.5, 1e-12);
  }
}

TEST(BezierGait, TargetsPutTheWheelsOnTheirPaths) {
  BezierGait g(bezier_setup());
  const GaitConfig& c = g.config();
  std::array<double, 16> q{};
  // Standing still during the settle time: every wheel at its nominal stance point, hips at default, wheels held.
  g.targets(0.1, 0.0, q.data());
  for (int i = 0; i < kLegCount; ++i) {
    const LegKinematics& l = g.leg(i);
    const robot::Vec3 f = l.foot(q[l.hl_action()], q[l.k_action()]);
    EXPECT_NEAR(f.x(), g.nominal(i)[0], 1e-9);
    EXPECT_NEAR(f.z(), -c.stance_height, 1e-9);
    EXPECT_DOUBLE_EQ(q[l.hu_action()], l.default_hu());
    EXPECT_DOUBLE_EQ(q[l.wheel_action()], 0.0);
  }
  // Walking (after the ramp): the wheel centre follows foot_offset exactly.
  const double t = c.settle_time + c.ramp_time + 0.37;
  g.targets(t, 0.0, q.data());
  for (int i = 0; i < kLegCount; ++i) {
    const LegKinematics& l = g.leg(i);
    const auto off = foot_offset(g.phase(i, t - c.settle_time), c.step_length, c.step_height, c.overshoot, c.duty);
    const robot::Vec3 f = l.foot(q[l.hl_action()], q[l.k_action()]);
    EXPECT_NEAR(f.x(), g.nominal(i)[0] + off[0], 1e-9);
    EXPECT_NEAR(f.z(), g.nominal(i)[1] + off[1], 1e-9);
  }
  // A full left turn: in stance the left wheels stand still under their hips, the right ones keep the full step.
  double right_min = 1, right_max = -1;
  for (double tt = t; tt < t + c.period; tt += 0.01) {
    g.targets(tt, 1.0, q.data());
    for (int i = 0; i < kLegCount; ++i) {
      if (g.phase(i, tt - c.settle_time) >= c.duty) continue;
      const LegKinematics& l = g.leg(i);
      const double dx = l.foot(q[l.hl_action()], q[l.k_action()]).x() - g.nominal(i)[0];
      if (i == 0 || i == 2) {
        EXPECT_NEAR(dx, 0.0, 1e-9);
      } else {
        right_min = std::min(right_min, dx);
        right_max = std::max(right_max, dx);
      }
    }
  }
  EXPECT_NEAR(right_max - right_min, c.step_length, 0.002);
}

TEST(BezierGait, ActionsReproduceTheTargetsThroughTheTaskScaling) {
  BezierGait g(bezier_setup());
  std::array<float, 52> obs{};
  std::array<float, 16> a{};
  std::array<double, 16> q{};
  const double t = 2.2;
  g.act(obs.data(), t, a.data());
  g.targets(t, 0.0, q.data());
  const auto& q0 = robot::joint_map(*wh::test::wheely()).default_pos;
  const sim::SimConfig& s = g.setup().sim;
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(q0[k] + s.leg_action_scale * a[k], q[k], 1e-6);
  for (int k = 12; k < 16; ++k) EXPECT_EQ(a[k], 0.0f);
}

TEST(BezierGait, RejectsBadSettings) {
  GaitConfig c;
  c.duty = 1.0;
  EXPECT_THROW(BezierGait(bezier_setup(), c), UsageError);
  c = GaitConfig{};
  c.stance_height = 0.25;  // beyond the 0.2 m of thigh + shank
  EXPECT_THROW(BezierGait(bezier_setup(), c), UsageError);
}

TEST(BezierGait, WalksForwardOnFlatGroundInSimulation) {
  sim::ode::ensure_initialized();
  task::TaskConfig tc;
  tc.randomize_friction = false;
  tc.randomize_base_mass = false;
  BezierGait g(bezier_setup());
  task::GoalEnv env(wh::test::wheely(), g.setup().sim, tc, 7);
  const terrain::Piece tile = flat_tile();
  env.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  const double x0 = env.world().state().base_pos[0];
  std::array<float, 16> a{};
  const double duration = 12.0;
  double x_walking = 0, t_walking = 0;
  while (env.world().state().t < duration - 1e-9) {
    const double t = env.world().state().t;
    g.act(env.observation(), t, a.data());
    const task::StepResult r = env.step(a.data());
    ASSERT_FALSE(r.done) << "ended at t = " << t << ": " << task::end_reason_name(r.reason);
    if (t_walking == 0 && env.world().state().t >= 2.0) {
      t_walking = env.world().state().t;
      x_walking = env.world().state().base_pos[0];
    }
  }
  const sim::State& s = env.world().state();
  const double speed = (s.base_pos[0] - x_walking) / (s.t - t_walking);
  EXPECT_GT(s.base_pos[0] - x0, 0.7);  // about 0.09 m/s for 11 s of walking
  // Forward, near the speed it was calibrated to (the paper's 0.093 m/s), upright and straight.
  EXPECT_GT(speed, 0.07);
  EXPECT_LT(speed, 0.12);
  EXPECT_LT(s.projected_gravity[2], -0.95);
  EXPECT_LT(std::fabs(s.base_pos[1] - 5.0), 0.1);
  EXPECT_LT(std::fabs(task::yaw_of(s.base_quat)), 0.15);
}

TEST(BezierGait, SteersTowardAGoalOffToTheSide) {
  sim::ode::ensure_initialized();
  task::TaskConfig tc;
  tc.randomize_friction = false;
  tc.randomize_base_mass = false;
  BezierGait g(bezier_setup());
  task::GoalEnv env(wh::test::wheely(), g.setup().sim, tc, 3);
  terrain::Piece tile = flat_tile();
  tile.goal.center = {4.0, 7.5, 0};  // 3.5 m ahead, 2.5 m to the left: 35 degrees off the spawn heading
  env.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  std::array<float, 16> a{};
  const double start_error = std::fabs(env.observation()[task::kObsHeadingError]);
  while (env.world().state().t < 15.0) {
    g.act(env.observation(), env.world().state().t, a.data());
    ASSERT_FALSE(env.step(a.data()).done);
  }
  EXPECT_GT(start_error, 0.5);
  EXPECT_GT(task::yaw_of(env.world().state().base_quat), 0.3);  // turned left, toward the goal
  EXPECT_LT(std::fabs(env.observation()[task::kObsHeadingError]), 0.25);
}
