// The joints' motors (lib/sim/world_motors): the implicit PD torque, clipped to the effort, and the rated speeds
// motors never drive joints past.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <ode/ode.h>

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
