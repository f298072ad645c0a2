// Wheely's joint conventions on our URDF: the action order, the default pose, the stance it gives and which way
// each wheel rolls forward.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "robot/urdf.hpp"
#include "robot/wheely.hpp"
#include "robot_test_util.hpp"

using namespace wh::robot;
using namespace robot_test;

TEST(RobotWheely, OurJointsFollowTheFiguresAndTheOrder) {
  Model m = load_urdf(kOurs);
  JointMap map = joint_map(m);
  ASSERT_TRUE(map.wheely);
  ASSERT_EQ(map.size(), 16u);
  for (size_t k = 0; k < 16; ++k) {
    EXPECT_EQ(map.names[k], wheely_joint_names()[k]);
    const Joint& j = m.joints[map.model_joint[k]];
    if (k < 12) {
      EXPECT_EQ(j.type, JointType::Revolute) << j.name;
      EXPECT_DOUBLE_EQ(j.effort, 6.86) << j.name;
      EXPECT_DOUBLE_EQ(j.velocity, 8.06) << j.name;
      EXPECT_FALSE(map.velocity_control[k]);
      EXPECT_GE(map.default_pos[k], j.lower);
      EXPECT_LE(map.default_pos[k], j.upper);
    } else {
      EXPECT_EQ(j.type, JointType::Continuous) << j.name;
      EXPECT_DOUBLE_EQ(j.effort, 3.43) << j.name;
      EXPECT_TRUE(map.velocity_control[k]);
    }
    if (k < 12 && k % 3 == 0) {
      EXPECT_DOUBLE_EQ(j.lower, -0.5);
      EXPECT_DOUBLE_EQ(j.upper, 0.5);
    }
    EXPECT_NEAR(map.default_pos[k], wheely_default_pose()[k], 1e-15);
  }
}

TEST(RobotWheely, DefaultPoseStandsLevelOnFourWheels) {
  Model m = load_urdf(kOurs);
  JointMap map = joint_map(m);
  std::vector<double> q(m.joints.size(), 0.0);
  for (size_t k = 0; k < map.size(); ++k) q[map.model_joint[k]] = map.default_pos[k];
  std::vector<Transform> fk = m.forward_kinematics(q);
  double z0 = 0;
  for (const char* leg : {"FL", "FR", "BL", "BR"}) {
    const int w = m.body_index(std::string(leg) + "_wheel");
    const int hl = m.body_index(std::string(leg) + "_upper_leg");
    Vec3 wc = fk[w] * body_named(m, std::string(leg) + "_wheel").com;
    if (z0 == 0) z0 = wc.z();
    EXPECT_NEAR(wc.z(), z0, 1e-12) << leg << ": all wheel centres at one height";
    // Upper leg 30 deg down and back, lower leg 60 deg further: in the leg's plane the wheel axle sits 0.10 m
    // straight below the hip pitch axis and 0.071 m outboard of it, whatever the 5 deg abduction.
    Vec3 d = fk[w].translation() - fk[hl].translation();
    EXPECT_NEAR(d.norm(), std::hypot(0.1, 0.0455 + 0.0255), 1e-12) << leg;
    EXPECT_NEAR(d.x(), 0.0, 1e-12) << leg << ": the wheel is straight below the hip pitch axis";
    EXPECT_GT(std::abs(wc.y()), 0.2) << leg << ": legs splay outward";
  }
  EXPECT_NEAR(z0, -0.0886, 1e-3);
}

TEST(RobotWheely, ARobotWithoutWheelyJointsIsDrivenInModelOrder) {
  const std::string link = "<inertial><mass value='1'/><inertia ixx='0.01' ixy='0' ixz='0' iyy='0.01' iyz='0' izz='0.01'/></inertial>";
  Model m = parse_urdf("<robot name='t'><link name='a'>" + link + "</link><link name='b'>" + link + "</link><link name='c'>" +
                           link + "</link><joint name='hinge' type='revolute'><parent link='a'/><child link='b'/>"
                           "<limit lower='0.2' upper='1' effort='1' velocity='1'/></joint><joint name='wheel' "
                           "type='continuous'><parent link='a'/><child link='c'/></joint></robot>",
                       kData, "t.urdf");
  JointMap map = joint_map(m);
  EXPECT_FALSE(map.wheely);
  EXPECT_EQ(map.names, (std::vector<std::string>{"hinge", "wheel"}));
  EXPECT_EQ(map.default_pos, (std::vector<double>{0.2, 0.0})) << "0 clamped into the hinge's limits";
  EXPECT_EQ(map.velocity_control, (std::vector<bool>{false, true}));
}

TEST(RobotWheely, ForwardWheelSignsCoverEveryWheelAndNoLeg) {
  Model m = load_urdf(kOurs);
  const JointMap map = joint_map(m);
  const std::vector<double> signs = forward_wheel_signs(m);
  ASSERT_EQ(signs.size(), map.size());
  for (size_t k = 0; k < map.size(); ++k) {
    if (map.velocity_control[k]) EXPECT_TRUE(signs[k] == 1.0 || signs[k] == -1.0) << map.names[k];
    else EXPECT_EQ(signs[k], 0.0) << map.names[k];
  }
}

TEST(RobotWheely, AWheelRollsForwardAlongItsAxisCrossUpOrIsRefused) {
  const std::string link = "<inertial><mass value='1'/><inertia ixx='0.01' ixy='0' ixz='0' iyy='0.01' iyz='0' izz='0.01'/></inertial>";
  auto robot = [&](const std::string& axis) {
    return parse_urdf("<robot name='t'><link name='a'>" + link + "</link><link name='c'>" + link + "</link>"
                      "<joint name='wheel' type='continuous'><parent link='a'/><child link='c'/><axis xyz='" + axis +
                          "'/></joint></robot>",
                      kData, "t.urdf");
  };
  EXPECT_EQ(forward_wheel_signs(robot("0 1 0")), (std::vector<double>{1.0}));   // (0, 1, 0) x z = +x
  EXPECT_EQ(forward_wheel_signs(robot("0 -1 0")), (std::vector<double>{-1.0}));
  try {
    forward_wheel_signs(robot("1 0 0"));
    ADD_FAILURE() << "an axle along x rolls neither way";
  } catch (const wh::UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "t.urdf: joint 'wheel' does not roll along the base's x axis, so 'forward' is not "
                                     "defined for it (drive mode needs wheels whose axes are across the base)");
  }
}
