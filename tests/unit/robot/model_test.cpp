// The robot model without a file: inertia of solids, lookups by name and forward kinematics of a built tree.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "robot/model.hpp"

using namespace wh::robot;

namespace {

// Three bodies: a root, a hinge about z 1 m up, and a slider along the hinge body's x, 1 m out.
Model hinge_and_slider() {
  Model m;
  m.name = "t";
  for (const char* n : {"a", "b", "c"}) {
    Body b;
    b.name = n;
    b.links = {n};
    b.mass = 1;
    m.bodies.push_back(b);
  }
  m.bodies[1].links.push_back("b_sensor");
  Joint h;
  h.name = "Hinge_One";
  h.parent = 0;
  h.child = 1;
  h.origin.translation() = Vec3(0, 0, 1);
  h.axis = Vec3::UnitZ();
  Joint s = h;
  s.name = "slide";
  s.type = JointType::Prismatic;
  s.parent = 1;
  s.child = 2;
  s.origin = Transform::Identity();
  s.origin.translation() = Vec3(1, 0, 0);
  s.axis = Vec3::UnitX();
  m.joints = {h, s};
  m.bodies[1].parent_joint = 0;
  m.bodies[2].parent_joint = 1;
  m.frames = {{"a", 0, Transform::Identity()}, {"b", 1, Transform::Identity()}, {"b_sensor", 1, Transform::Identity()},
              {"c", 2, Transform::Identity()}};
  return m;
}

}  // namespace

TEST(RobotModel, SolidInertiasAreTheTextbookOnes) {
  const Mat3 box = box_inertia(12, Vec3(1, 2, 3));
  EXPECT_DOUBLE_EQ(box(0, 0), 4 + 9);
  EXPECT_DOUBLE_EQ(box(1, 1), 1 + 9);
  EXPECT_DOUBLE_EQ(box(2, 2), 1 + 4);
  EXPECT_EQ(box(0, 1), 0);
  const Mat3 cyl = cylinder_inertia(12, 1, 2);  // m (3 r^2 + l^2) / 12 across, m r^2 / 2 along z
  EXPECT_DOUBLE_EQ(cyl(0, 0), 3 + 4);
  EXPECT_DOUBLE_EQ(cyl(1, 1), 3 + 4);
  EXPECT_DOUBLE_EQ(cyl(2, 2), 6);
  EXPECT_DOUBLE_EQ(sphere_inertia(5, 2)(1, 1), 0.4 * 5 * 4);
}

TEST(RobotModel, LookupsByNameFindJointsLooselyAndMergedLinksOnTheirBody) {
  Model m = hinge_and_slider();
  EXPECT_DOUBLE_EQ(m.total_mass(), 3);
  EXPECT_FALSE(m.fixed_base());
  EXPECT_FALSE(m.has_meshes());
  EXPECT_EQ(m.joint_index("slide"), 1);
  EXPECT_EQ(m.joint_index("hingeone"), 0) << "'_' and case ignored";
  EXPECT_EQ(m.joint_index("HINGE-ONE"), 0);
  EXPECT_EQ(m.joint_index("hinge"), -1);
  EXPECT_EQ(m.body_index("c"), 2);
  EXPECT_EQ(m.body_index("b_sensor"), 1) << "a merged link names its body";
  EXPECT_EQ(m.body_index("nothing"), -1);
  EXPECT_EQ(m.frame_index("b_sensor"), 2);
  EXPECT_EQ(m.frame_index("B_SENSOR"), -1) << "frames are exact names";
  Collision mesh;
  mesh.type = GeomType::Mesh;
  m.bodies[2].collisions.push_back(mesh);
  EXPECT_TRUE(m.has_meshes());
  EXPECT_STREQ(geom_type_name(GeomType::Capsule), "capsule");
  EXPECT_STREQ(joint_type_name(JointType::Prismatic), "prismatic");
}

TEST(RobotModel, ForwardKinematicsOfAHingeAndASlider) {
  Model m = hinge_and_slider();
  std::vector<Transform> fk = m.forward_kinematics({M_PI / 2, 0.5});
  ASSERT_EQ(fk.size(), 3u);
  EXPECT_LT((fk[1].translation() - Vec3(0, 0, 1)).norm(), 1e-15);
  // Turning the hinge 90 deg about z swings c's slider (1 + 0.5 along b's x) onto the y axis.
  EXPECT_LT((fk[2].translation() - Vec3(0, 1.5, 1)).norm(), 1e-12);
  EXPECT_LT((fk[2].linear() * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-12) << "c turned with b";
  EXPECT_THROW(m.forward_kinematics({0.0}), wh::Error) << "one position per joint";
}
