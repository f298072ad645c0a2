// Sensing (lib/sim/world_sense): the energy the motors put in is the integral of the power the state reports.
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
