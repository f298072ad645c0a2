// Sensing (lib/sim/world_sense): what the IMU and the state read at rest, the centre of mass and the mechanical
// energy from the bodies, and the energy the motors put in as the integral of the power the state reports.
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

TEST(SimWheely, EnergyIsTheIntegralOfPower) {
  SimConfig cfg;
  auto w = landed(cfg, 0.5);
  const double e0 = w->state().energy;
  auto a = drive_action(cfg, 10);
  a[1] = 1.0;  // and bend a hip, so legs work too
  w->set_action(a.data());
  double integral = 0;
  for (int i = 0; i < 50; ++i) {
    w->step();
    integral += w->state().power * cfg.control_dt();
  }
  EXPECT_GT(integral, 0.1);
  EXPECT_NEAR(w->state().energy - e0, integral, 1e-9 * integral);
}

TEST(SimWorldSense, AtRestTheImuReadsGravityAndTheStateIsTheBodies) {
  SimConfig cfg;
  World w(wheely(), cfg, Ground::plane(0), 1);
  Spawn tilted;
  tilted.heading = 0.4;  // a yaw does not change what gravity looks like from the base
  w.reset(tilted);
  // sense() ran at the reset, at rest: gravity straight down the base's z, the accelerometer +g up, no rates.
  const State& s = w.state();
  EXPECT_NEAR(s.projected_gravity[0], 0, 1e-12);
  EXPECT_NEAR(s.projected_gravity[1], 0, 1e-12);
  EXPECT_NEAR(s.projected_gravity[2], -1, 1e-12);
  EXPECT_NEAR(s.imu_lin_acc[2], cfg.gravity, 1e-9);
  for (double v : s.imu_ang_vel) EXPECT_EQ(v, 0);
  for (double v : s.base_lin_vel) EXPECT_EQ(v, 0);
  EXPECT_NEAR(s.base_pos[2], cfg.spawn_height, 1e-12);
  // The centre of mass is the mass-weighted mean of the bodies' centres.
  double m = 0, x = 0, y = 0, z = 0;
  for (size_t i = 0; i < w.model().bodies.size(); ++i) {
    if (!w.body(i)) continue;
    dMass bm;
    dBodyGetMass(w.body(i), &bm);
    const dReal* q = dBodyGetPosition(w.body(i));
    m += bm.mass;
    x += bm.mass * q[0];
    y += bm.mass * q[1];
    z += bm.mass * q[2];
  }
  const auto c = w.com_position();
  EXPECT_NEAR(c[0], x / m, 1e-12);
  EXPECT_NEAR(c[1], y / m, 1e-12);
  EXPECT_NEAR(c[2], z / m, 1e-12);
  // A passive world: energy is kinetic plus potential, and at rest it is m g z of the centre of mass.
  EXPECT_NEAR(w.mechanical_energy(), m * cfg.gravity * c[2], 1e-9);
  EXPECT_EQ(s.energy, 0);
  EXPECT_EQ(s.power, 0);
}
