// Building the robot in ODE (lib/sim/world_build): every body with its URDF mass, the base's added mass, hinge
// stops at the URDF limits (measured from the middle of each range), and a reset that puts joints where asked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <ode/ode.h>

#include "core/error.hpp"
#include "robot/wheely.hpp"
#include "sim/world.hpp"
#include "world_test_util.hpp"

using namespace wh;
using namespace wh::sim;
using namespace world_test;

namespace {

double body_mass(dBodyID b) {
  dMass m;
  dBodyGetMass(b, &m);
  return m.mass;
}

}  // namespace

TEST(SimWorldBuild, BodiesCarryTheirUrdfMassesAndTheBaseItsAddedMass) {
  World w(wheely(), SimConfig{}, Ground::plane(0), 1);
  const robot::Model& m = w.model();
  double total = 0;
  for (size_t i = 0; i < m.bodies.size(); ++i) {
    if (m.bodies[i].is_world) continue;
    EXPECT_NEAR(body_mass(w.body(i)), m.bodies[i].mass, 1e-12) << m.bodies[i].name;
    total += body_mass(w.body(i));
  }
  EXPECT_NEAR(total, m.total_mass(), 1e-9);
  const double base = body_mass(w.body(w.base_body()));
  w.set_added_base_mass(1.25);
  EXPECT_NEAR(body_mass(w.body(w.base_body())), base + 1.25, 1e-12);
  EXPECT_EQ(w.added_base_mass(), 1.25);
  try {
    w.set_added_base_mass(-base);
    ADD_FAILURE() << "a massless base was accepted";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "added base mass must be finite and above minus the base mass");
  }
  // A fixed-base robot's first moving body is its base.
  World p(load(kData + "/pendulum.urdf"), SimConfig{}, Ground::plane(0), 1);
  EXPECT_EQ(p.base_body(), 1u);
  EXPECT_EQ(w.base_body(), 0u);
}

TEST(SimWorldBuild, HingeStopsAreTheUrdfLimitsAndResetPlacesTheJoints) {
  World w(wheely(), SimConfig{}, Ground::plane(0), 1);
  const robot::Model& m = w.model();
  ASSERT_TRUE(w.joint_map().wheely);
  int limited = 0;
  for (size_t k = 0; k < w.action_size(); ++k) {
    const robot::Joint& j = m.joints[w.joint_map().model_joint[k]];
    if (!j.limited || j.type != robot::JointType::Revolute) continue;
    ++limited;
    const double mid = 0.5 * (j.lower + j.upper);
    const double lo = dJointGetHingeParam(w.ode_joint(k), dParamLoStop);
    const double hi = dJointGetHingeParam(w.ode_joint(k), dParamHiStop);
    EXPECT_NEAR(lo + mid, std::max(j.lower, mid - std::numbers::pi + 0.05), 1e-12) << j.name;
    EXPECT_NEAR(hi + mid, std::min(j.upper, mid + std::numbers::pi - 0.05), 1e-12) << j.name;
  }
  EXPECT_EQ(limited, 12) << "every leg joint is limited; the wheels are continuous";
  // reset(): the default pose, or the joint positions asked for.
  w.reset(Spawn{});
  const auto& pose = robot::wheely_default_pose();
  for (size_t k = 0; k < 12; ++k) EXPECT_NEAR(w.joint_position(k), pose[k], 1e-9) << k;
  Spawn s;
  s.joint_pos.assign(pose.begin(), pose.end());
  s.joint_pos[2] += 0.2;
  w.reset(s);
  EXPECT_NEAR(w.joint_position(2), pose[2] + 0.2, 1e-9);
  EXPECT_NEAR(w.joint_position(1), pose[1], 1e-9);
}
