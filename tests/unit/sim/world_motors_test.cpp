// The joints' motors (lib/sim/world_motors): the implicit PD torque, clipped to the effort, and the rated speeds
// motors never drive joints past; an episode's actuator errors (the delay line, the lag, strength and gain errors,
// joint friction).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <vector>

#include <ode/ode.h>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "robot/model.hpp"
#include "sim/ode_pose.hpp"
#include "sim/world.hpp"
#include "world_test_util.hpp"

using namespace wh;
using namespace wh::sim;
using namespace world_test;

// The joint rate as the motor row sees it: the relative angular velocity of the two bodies about the axis
// the joint had at the start of the step (ODE's reported rate uses the end-of-step axis, a second-order difference).
double rate_about(dJointID j, const dVector3 axis) {
  dBodyID c = dJointGetBody(j, 0), p = dJointGetBody(j, 1);
  const dReal* wc = dBodyGetAngularVel(c);
  dVector3 wp = {0, 0, 0, 0};
  if (p) {
    const dReal* w = dBodyGetAngularVel(p);
    for (int i = 0; i < 3; ++i) wp[i] = w[i];
  }
  return axis[0] * (wc[0] - wp[0]) + axis[1] * (wc[1] - wp[1]) + axis[2] * (wc[2] - wp[2]);
}

TEST(SimWheely, TorqueReadBackIsTheClippedImplicitPd) {
  SimConfig cfg;
  auto w = landed(cfg, 0.5);
  Rng rng(3);
  std::vector<double> a(16);
  const double h = cfg.dt;
  int unclipped = 0, clipped = 0;
  for (int c = 0; c < 40; ++c) {
    for (double& x : a) x = rng.uniform(-4, 4);
    w->set_action(a.data());
    for (int s = 0; s < cfg.decimation; ++s) {
      std::vector<double> q0(16), qd0(16);
      std::vector<std::array<dReal, 4>> axis(16);
      for (size_t k = 0; k < 16; ++k) {
        q0[k] = w->joint_position(k);
        qd0[k] = w->joint_velocity(k);
        dJointGetHingeAxis(w->ode_joint(k), axis[k].data());
      }
      w->physics_step();
      ASSERT_FALSE(w->blown_up());
      for (size_t k = 0; k < 16; ++k) {
        const robot::Joint& j = w->model().joints[w->joint_map().model_joint[k]];
        const double tau = w->applied_torque(k);
        const double qd = rate_about(w->ode_joint(k), axis[k].data());
        const double target = k < 12 ? w->joint_map().default_pos[k] + cfg.leg_action_scale * a[k]
                                     : cfg.wheel_action_scale * a[k];
        const double pd = k < 12 ? cfg.leg_kp * (target - q0[k] - h * qd) - cfg.leg_kd * qd
                                 : cfg.wheel_kp * (target - qd) - cfg.wheel_kd * (qd - qd0[k]) / h;
        ASSERT_LE(std::abs(tau), j.effort * (1 + 1e-9)) << j.name;
        if (w->speed_held(k)) continue;  // at its rated speed the motor holds that speed instead of the PD
        if (std::abs(pd) < j.effort * 0.999) {
          EXPECT_NEAR(tau, pd, 1e-6 * j.effort) << j.name << ": unclipped torque is the implicit PD";
          ++unclipped;
        } else if (std::abs(tau) > j.effort * 0.999) {
          EXPECT_GT(tau * pd, 0) << j.name << ": clipped on the PD's side";
          ++clipped;
        }
      }
    }
  }
  EXPECT_GT(unclipped, 1000);
  EXPECT_GT(clipped, 10);
}

TEST(SimWheely, MotorsNeverDriveJointsPastTheirRatedSpeed) {
  SimConfig cfg;
  cfg.gravity = 0;  // floating, so nothing but the motors moves the legs
  World w(wheely(), cfg, Ground::plane(-10), 1);
  std::vector<double> a(16, 0.0);
  double fastest_leg = 0, fastest_wheel = 0;
  for (int i = 0; i < 100; ++i) {
    for (size_t k = 0; k < 16; ++k) a[k] = (i / 10) % 2 ? 100.0 : -100.0;  // saturate, reversing every 0.2 s
    w.set_action(a.data());
    for (int s = 0; s < cfg.decimation; ++s) {
      w.physics_step();
      for (size_t k = 0; k < 12; ++k) fastest_leg = std::max(fastest_leg, std::abs(w.joint_velocity(k)));
      for (size_t k = 12; k < 16; ++k) fastest_wheel = std::max(fastest_wheel, std::abs(w.joint_velocity(k)));
    }
  }
  EXPECT_GT(fastest_leg, 7.5);
  EXPECT_LT(fastest_leg, 8.06 * 1.1) << "leg joints: rated 8.06 rad/s";
  EXPECT_GT(fastest_wheel, 20.0);
  EXPECT_LE(fastest_wheel, 25.0 * 1.01) << "wheels reach their target, 0.25 x 100 rad/s";
}

// A joint held at its rated speed reads a hair under it (ODE reports the rate about the end-of-step axis), so
// without a tolerance it drops out of holding and is caught again a step later at the cost of a second physics
// step. With it: under random saturating leg targets no motor ever drives its joint past the rated speed, and the
// world re-steps far less often.
TEST(SimWheely, HeldJointsStayHeldWithoutSecondSteps) {
  uint64_t resteps[2] = {0, 0};
  for (int variant = 0; variant < 2; ++variant) {
    SimConfig cfg;
    cfg.held_read_tolerance = variant == 0 ? 0.0 : 1e-3;
    World w(wheely(), cfg, Ground::plane(0), 2);
    w.reset(Spawn{});
    Rng rng(9);
    std::vector<double> act(16);
    w.clear_timing();
    double worst = 0;
    for (int i = 0; i < 150; ++i) {
      for (size_t k = 0; k < 16; ++k) act[k] = (k < 12 ? 6.0 : 60.0) * (rng.uniform() - 0.5);
      w.set_action(act.data());
      w.step();
      ASSERT_FALSE(w.blown_up());
      for (size_t k = 0; k < 12; ++k)
        if (w.state().joint_torque[k] * w.state().joint_vel[k] > 0) worst = std::max(worst, std::abs(w.state().joint_vel[k]));
    }
    if (variant == 1) {
      EXPECT_LT(worst, 8.06 * (1 + 1e-3)) << "a motor drove its joint past its rated speed";
    }
    resteps[variant] = w.timing().resteps;
  }
  EXPECT_GT(resteps[0], 0u);
  EXPECT_LT(resteps[1], resteps[0] * 3 / 4) << "held joints kept dropping out";
}

namespace {

// Wheely floating (no gravity, well above the ground), so that only the motors move its joints.
std::unique_ptr<World> floating(const SimConfig& cfg) {
  auto w = std::make_unique<World>(wheely(), cfg, Ground::plane(-10), 3);
  w->reset(Spawn{});
  return w;
}

// The leg and wheel targets of command n of a test's sequence (action order).
std::vector<double> command(const World& w, int n) {
  std::vector<double> t(w.action_size());
  for (size_t k = 0; k < t.size(); ++k)
    t[k] = k < 12 ? w.joint_map().default_pos[k] + 0.3 * std::sin(0.05 * n + static_cast<double>(k)) : 5.0 * std::cos(0.07 * n + k);
  return t;
}

}  // namespace

TEST(SimActuatorErrors, ADelayOfKStepsDrivesTheMotorsToTheCommandKPhysicsStepsOld) {
  SimConfig cfg;
  cfg.gravity = 0;
  const int k = 3;
  auto delayed = floating(cfg), shifted = floating(cfg);
  ActuatorErrors e;
  e.delay_steps = k;
  delayed->set_actuator_errors(e);
  delayed->reset(Spawn{});
  std::vector<double> rest(delayed->action_size());
  for (size_t j = 0; j < rest.size(); ++j) rest[j] = delayed->motor_target(j);
  for (int n = 0; n < 40; ++n) {
    // One command a physics step: the delayed world gets command n, the other the one k steps older (before the
    // first k, the pose it was reset to).
    const std::vector<double> now = command(*delayed, n), old = n >= k ? command(*delayed, n - k) : rest;
    delayed->set_targets(now.data());
    shifted->set_targets(old.data());
    delayed->physics_step();
    shifted->physics_step();
    for (size_t j = 0; j < now.size(); ++j) {
      ASSERT_EQ(delayed->motor_target(j), old[j]) << "step " << n << ", joint " << j;
      // The same targets give the same physics, bit for bit.
      ASSERT_EQ(delayed->joint_position(j), shifted->joint_position(j)) << "step " << n << ", joint " << j;
      ASSERT_EQ(delayed->applied_torque(j), shifted->applied_torque(j)) << "step " << n << ", joint " << j;
    }
  }
  delayed->sense();
  for (size_t j = 0; j < rest.size(); ++j) EXPECT_EQ(delayed->state().joint_target[j], command(*delayed, 39 - k)[j]);
  // A reset starts the delay line again from the reset pose.
  delayed->reset(Spawn{});
  for (size_t j = 0; j < rest.size(); ++j) EXPECT_EQ(delayed->motor_target(j), rest[j]);
}

TEST(SimActuatorErrors, TheLagMovesTheTargetOneMinusLagOfTheWayEachCommand) {
  SimConfig cfg;
  cfg.gravity = 0;
  auto w = floating(cfg);
  ActuatorErrors e;
  e.lag = 0.75;
  w->set_actuator_errors(e);
  w->reset(Spawn{});
  std::vector<double> expected(w->action_size());
  for (size_t j = 0; j < expected.size(); ++j) expected[j] = w->motor_target(j);
  std::vector<double> a(w->action_size(), 0.0);
  for (int n = 0; n < 5; ++n) {
    for (size_t j = 0; j < a.size(); ++j) a[j] = 0.5 + 0.1 * n;
    w->set_action(a.data());
    w->step();
    for (size_t j = 0; j < a.size(); ++j) {
      const double commanded = j < 12 ? w->joint_map().default_pos[j] + cfg.leg_action_scale * a[j] : cfg.wheel_action_scale * a[j];
      expected[j] = 0.75 * expected[j] + 0.25 * commanded;
      EXPECT_DOUBLE_EQ(w->state().joint_target[j], expected[j]) << "command " << n << ", joint " << j;
    }
  }
}

// Every physics step of one run of random actions: each unheld motor's torque is the implicit PD with kp and kd
// times their scales and strength, clipped to strength times its effort.
void expect_scaled_pd(double strength, double kp_scale, double kd_scale) {
  SimConfig cfg;
  auto w = landed(cfg, 0.5);
  ActuatorErrors e;
  e.strength.assign(16, strength);
  e.kp_scale.assign(16, kp_scale);
  e.kd_scale.assign(16, kd_scale);
  w->set_actuator_errors(e);
  Rng rng(3);
  std::vector<double> a(16);
  const double h = cfg.dt;
  int unclipped = 0, clipped = 0;
  for (int c = 0; c < 40; ++c) {
    for (double& x : a) x = rng.uniform(-4, 4);
    w->set_action(a.data());
    for (int s = 0; s < cfg.decimation; ++s) {
      std::vector<double> q0(16), qd0(16);
      std::vector<std::array<dReal, 4>> axis(16);
      for (size_t k = 0; k < 16; ++k) {
        q0[k] = w->joint_position(k);
        qd0[k] = w->joint_velocity(k);
        dJointGetHingeAxis(w->ode_joint(k), axis[k].data());
      }
      w->physics_step();
      ASSERT_FALSE(w->blown_up());
      for (size_t k = 0; k < 16; ++k) {
        const double effort = strength * w->model().joints[w->joint_map().model_joint[k]].effort;
        const double tau = w->applied_torque(k);
        const double qd = rate_about(w->ode_joint(k), axis[k].data());
        const double kp = strength * kp_scale * (k < 12 ? cfg.leg_kp : cfg.wheel_kp);
        const double kd = strength * kd_scale * (k < 12 ? cfg.leg_kd : cfg.wheel_kd);
        const double target = w->motor_target(k);
        const double pd = k < 12 ? kp * (target - q0[k] - h * qd) - kd * qd : kp * (target - qd) - kd * (qd - qd0[k]) / h;
        ASSERT_LE(std::abs(tau), effort * (1 + 1e-9)) << k;
        if (w->speed_held(k)) continue;
        if (std::abs(pd) < effort * 0.999) {
          EXPECT_NEAR(tau, pd, 1e-6 * effort) << k;
          ++unclipped;
        } else if (std::abs(tau) > effort * 0.999) {
          EXPECT_NEAR(std::abs(tau), effort, 1e-6 * effort) << k << ": clipped at strength x effort";
          ++clipped;
        }
      }
    }
  }
  EXPECT_GT(unclipped, 1000);
  EXPECT_GT(clipped, 10);
}

TEST(SimActuatorErrors, StrengthScalesTheMotorsTorqueAndEffort) { expect_scaled_pd(0.85, 1.0, 1.0); }

TEST(SimActuatorErrors, GainErrorsScaleKpAndKd) { expect_scaled_pd(1.0, 1.15, 0.85); }

// The passive pendulum of tests/data (1 kg at 0.5 m about y), let go at 60 degrees with joint friction.
std::unique_ptr<World> pendulum_with(const ActuatorErrors& e) {
  SimConfig cfg;
  cfg.wheel_kp = cfg.wheel_kd = 0;  // the pivot is velocity-controlled: zero gains make it passive
  auto w = std::make_unique<World>(load(kData + "/pendulum.urdf"), cfg, Ground::plane(0), 1);
  w->set_actuator_errors(e);
  Spawn s;
  s.joint_pos = {M_PI / 3};
  w->reset(s);
  return w;
}

TEST(SimActuatorErrors, CoulombFrictionHoldsAJointBelowItAndTakesItsTorqueTimesTheAngleAbove) {
  const double gravity_torque = 1.0 * 9.81 * 0.5 * std::sin(M_PI / 3);  // 4.25 N m at the start
  ActuatorErrors holding;
  holding.coulomb = {gravity_torque * 1.1};
  auto held = pendulum_with(holding);
  for (int i = 0; i < 400; ++i) held->physics_step();  // 2 s
  EXPECT_NEAR(held->joint_position(0), M_PI / 3, 1e-6) << "static friction above the gravity torque holds it";

  // Below: it swings, and by the first turning point friction has taken its torque times the angle swept.
  ActuatorErrors sliding;
  sliding.coulomb = {1.0};
  auto w = pendulum_with(sliding);
  const double e0 = w->mechanical_energy(), q0 = w->joint_position(0);
  double prev = 0;
  for (int i = 0; i < 2000; ++i) {
    w->physics_step();
    const double v = w->joint_velocity(0);
    if (i > 0 && prev * v <= 0 && prev != 0) break;
    prev = v;
  }
  const double swept = std::abs(w->joint_position(0) - q0);
  EXPECT_GT(swept, 1.0);
  EXPECT_NEAR(e0 - w->mechanical_energy(), 1.0 * swept, 0.02 * swept);
}

TEST(SimActuatorErrors, ViscousFrictionTakesItsCoefficientTimesTheSpeedSquared) {
  ActuatorErrors e;
  e.viscous = {0.05};
  auto w = pendulum_with(e);
  const double e0 = w->mechanical_energy(), h = w->config().dt;
  double dissipated = 0;
  for (int i = 0; i < 400; ++i) {
    w->physics_step();
    const double v = w->joint_velocity(0);
    dissipated += 0.05 * v * v * h;
  }
  EXPECT_GT(dissipated, 0.1);
  EXPECT_NEAR(e0 - w->mechanical_energy(), dissipated, 0.03 * dissipated);
}

TEST(SimActuatorErrors, BadErrorsAreRefusedAndNoneLeavesTheWorldAsBuilt) {
  World w(wheely(), SimConfig{}, Ground::plane(0), 1);
  ActuatorErrors e;
  e.delay_steps = -1;
  EXPECT_THROW(w.set_actuator_errors(e), UsageError);
  e = ActuatorErrors{};
  e.lag = 1;
  EXPECT_THROW(w.set_actuator_errors(e), UsageError);
  e = ActuatorErrors{};
  e.strength.assign(3, 1.0);  // not one per joint
  EXPECT_THROW(w.set_actuator_errors(e), UsageError);
  e.strength.assign(16, 1.0);
  e.strength[2] = 0;
  EXPECT_THROW(w.set_actuator_errors(e), UsageError);
  e = ActuatorErrors{};
  e.coulomb.assign(16, NAN);
  EXPECT_THROW(w.set_actuator_errors(e), UsageError);
  EXPECT_FALSE(w.actuator_errors().any());
}

TEST(SimActuatorErrors, NeutralErrorsLeaveTheRunBitForBit) {
  SimConfig cfg;
  auto plain = landed(cfg, 0.2), neutral = landed(cfg, 0.2);
  ActuatorErrors e;
  e.strength.assign(16, 1.0);
  e.kp_scale.assign(16, 1.0);
  e.kd_scale.assign(16, 1.0);
  e.coulomb.assign(16, 0.0);
  e.viscous.assign(16, 0.0);
  neutral->set_actuator_errors(e);
  Rng rng(4);
  std::vector<double> a(16);
  for (int c = 0; c < 30; ++c) {
    for (double& x : a) x = rng.uniform(-2, 2);
    plain->set_action(a.data());
    neutral->set_action(a.data());
    plain->step();
    neutral->step();
  }
  EXPECT_EQ(plain->state().base_pos, neutral->state().base_pos);
  EXPECT_EQ(plain->state().joint_torque, neutral->state().joint_torque);
  EXPECT_EQ(plain->state().energy, neutral->state().energy);
}
