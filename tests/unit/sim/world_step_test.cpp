// Stepping (lib/sim/world_step): a control step is `decimation` physics steps; blow-ups are flagged, never leak
// non-finite values, and stop the world until reset.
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

TEST(SimWheely, BlowUpsAreFlaggedAndNeverLeakNonFiniteValues) {
  SimConfig cfg;
  auto w = landed(cfg, 0.2);
  const State before = w->state();
  dBodySetLinearVel(w->body(0), 1e6, 0, 0);  // an absurd velocity, as a diverging solver would produce
  w->step();
  ASSERT_TRUE(w->blown_up());
  const State& s = w->state();
  EXPECT_EQ(s.step, before.step) << "the state is the last good one";
  for (double v : s.base_pos) EXPECT_TRUE(std::isfinite(v));
  for (double v : s.joint_vel) EXPECT_TRUE(std::isfinite(v));
  w->step();
  EXPECT_EQ(w->state().step, before.step) << "a blown-up world does not step until reset";
  w->reset(Spawn{});
  EXPECT_FALSE(w->blown_up());
  w->step();
  EXPECT_EQ(w->state().step, 1);
}

TEST(SimWorldStep, AControlStepIsDecimationPhysicsSteps) {
  SimConfig cfg;
  cfg.decimation = 3;
  cfg.profile = true;
  World w(load(kData + "/box.urdf"), cfg, Ground::plane(0), 1);
  Spawn s;
  s.height = 3.0;
  w.reset(s);
  w.clear_timing();
  w.step();
  EXPECT_EQ(w.timing().steps, 3u);
  EXPECT_EQ(w.timing().resteps, 0u);
  EXPECT_EQ(w.state().step, 1);
  EXPECT_DOUBLE_EQ(w.state().t, 3 * cfg.dt);
  // Free fall over those three physics steps: v = -g 3 dt exactly (semi-implicit Euler).
  EXPECT_NEAR(w.state().base_lin_vel[2], -cfg.gravity * 3 * cfg.dt, 1e-12);
  w.step();
  EXPECT_EQ(w.timing().steps, 6u);
  EXPECT_EQ(w.state().step, 2);
  EXPECT_DOUBLE_EQ(w.state().t, 6 * cfg.dt);
}
