// Contacts (lib/sim/world_contacts): Coulomb friction on an incline, and which links collide with each other.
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

TEST(SimPhysics, BoxOnAnInclineSlidesExactlyWhenTanAngleExceedsFriction) {
  for (double tan_theta : {0.40, 0.48, 0.52, 0.60}) {
    SimConfig cfg;
    cfg.friction = 0.5;
    auto ground = Ground::make({}, {ramp(tan_theta)}, std::nullopt);
    World w(load(kData + "/box.urdf"), cfg, ground, 1);
    const double th = std::atan(tan_theta);
    Eigen::Matrix3d R = Eigen::AngleAxisd(-th, Eigen::Vector3d::UnitY()).toRotationMatrix();
    Eigen::Vector3d n = R * Eigen::Vector3d::UnitZ();
    place(w, 0, n * 0.0505, R);
    double s_half = 0, v_half = 0, v_end = 0, s_end = 0;
    for (int i = 1; i <= 400; ++i) {  // 2 s
      w.physics_step();
      const dReal* p = dBodyGetPosition(w.body(0));
      const dReal* v = dBodyGetLinearVel(w.body(0));
      const double along = -(p[0] * std::cos(th) + p[2] * std::sin(th));  // distance down the slope
      const double speed = -(v[0] * std::cos(th) + v[2] * std::sin(th));
      if (i == 200) s_half = along, v_half = speed;
      if (i == 400) s_end = along, v_end = speed;
    }
    const double g = cfg.gravity;
    if (tan_theta < cfg.friction) {
      EXPECT_LT(std::abs(s_end), 1e-3) << "tan " << tan_theta << ": sticks";
    } else {
      const double a = g * (std::sin(th) - cfg.friction * std::cos(th));
      EXPECT_NEAR((v_end - v_half) / 1.0, a, 0.05 * a) << "tan " << tan_theta << ": slides at g (sin - mu cos)";
      EXPECT_NEAR(s_end - s_half, v_half + 0.5 * a, 0.05 * (v_half + 0.5 * a)) << "tan " << tan_theta;
    }
  }
}

// A chain of 0.1 m cubes hinged to the world 0.06 m apart, so each overlaps the next and the one after.
std::shared_ptr<const robot::Model> cube_chain(int links) {
  std::string xml = "<robot name='chain'><link name='world'/>";
  const std::string inertial =
      "<inertial><mass value='1'/><inertia ixx='0.00167' ixy='0' ixz='0' iyy='0.00167' iyz='0' izz='0.00167'/></inertial>"
      "<collision><geometry><box size='0.1 0.1 0.1'/></geometry></collision>";
  std::string parent = "world";
  for (int i = 0; i < links; ++i) {
    const std::string name = "l" + std::to_string(i);
    xml += "<link name='" + name + "'>" + inertial + "</link><joint name='j" + std::to_string(i) +
           "' type='continuous'><parent link='" + parent + "'/><child link='" + name + "'/><origin xyz='" +
           (i == 0 ? "0 0 1" : "0.03 0 0") + "'/><axis xyz='0 0 1'/></joint>";
    parent = name;
  }
  return std::make_shared<const robot::Model>(robot::parse_urdf(xml + "</robot>", kData, "chain.urdf"));
}

int self_contacts(const std::shared_ptr<const robot::Model>& m, bool self) {
  SimConfig cfg;
  cfg.gravity = 0;
  cfg.self_collision = self;
  cfg.wheel_kp = cfg.wheel_kd = 0;  // passive hinges
  World w(m, cfg, Ground::plane(-10), 1);
  w.physics_step();
  w.sense();
  EXPECT_EQ(w.state().contacts, 0);
  return w.state().self_contacts;
}

TEST(SimPhysics, AdjacentLinksNeverCollideOthersOnlyWithSelfCollision) {
  // Two overlapping links that share a joint: never.
  EXPECT_EQ(self_contacts(cube_chain(2), true), 0);
  // The first and third overlap too and share no joint: they collide, unless self-collision is off.
  EXPECT_GT(self_contacts(cube_chain(3), true), 0);
  EXPECT_EQ(self_contacts(cube_chain(3), false), 0);
}
