// URDF loader: our Wheely, the authors' and a ROS-style robot load with their real figures; bad files stop with
// one clear line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "robot/urdf.hpp"
#include "robot/wheely.hpp"
#include "robot_test_util.hpp"
#include "../test_support.hpp"

using namespace wh::robot;
using namespace robot_test;

namespace {

const std::string kAuthors = std::string(WHEELY_SOURCE_DIR) + "/../shared/reference/wheely-authors/URDFs/V2-9.urdf";

std::string error_of(const std::string& xml, const std::string& base_dir = kData) {
  return wh::test::error_of([&] { parse_urdf(xml, base_dir, "bad.urdf"); });
}

// A one-link robot with the given inertial and collision blocks.
std::string one_link(const std::string& inertial, const std::string& collision = "") {
  return "<robot name='t'><link name='body'>" + inertial + collision + "</link></robot>";
}

const std::string kGoodInertial =
    "<inertial><mass value='1'/><inertia ixx='0.01' ixy='0' ixz='0' iyy='0.01' iyz='0' izz='0.01'/></inertial>";

// Two links joined by a joint of the given type and extra elements.
std::string two_links(const std::string& type, const std::string& extra) {
  return "<robot name='t'><link name='a'>" + kGoodInertial + "</link><link name='b'>" + kGoodInertial +
         "</link><joint name='j' type='" + type + "'><parent link='a'/><child link='b'/>" + extra +
         "</joint></robot>";
}

}  // namespace

TEST(RobotUrdf, OursHasTheRealRobotsMassesAndShapes) {
  Model m = load_urdf(kOurs);
  EXPECT_EQ(m.bodies.size(), 17u);
  EXPECT_EQ(m.joints.size(), 16u);
  EXPECT_NEAR(m.total_mass(), kTotalMass, 1e-9);
  EXPECT_NEAR(m.total_mass(), 2.97, 0.005);
  EXPECT_FALSE(m.has_meshes());
  const Body& base = body_named(m, "base");
  EXPECT_DOUBLE_EQ(base.mass, kBaseMass);
  ASSERT_EQ(base.collisions.size(), 1u);
  EXPECT_EQ(base.collisions[0].type, GeomType::Box);
  // The 0.24 m side is the long, forward (x) axis.
  EXPECT_DOUBLE_EQ(base.collisions[0].size.x(), 0.24);
  EXPECT_DOUBLE_EQ(base.collisions[0].size.y(), 0.15);
  EXPECT_DOUBLE_EQ(base.collisions[0].size.z(), 0.10);
  for (const char* leg : {"FL", "FR", "BL", "BR"}) {
    std::string l = leg;
    EXPECT_DOUBLE_EQ(body_named(m, l + "_hip").mass, kHipMass);
    EXPECT_DOUBLE_EQ(body_named(m, l + "_upper_leg").mass, kUpperMass);
    EXPECT_DOUBLE_EQ(body_named(m, l + "_lower_leg").mass, kLowerMass);
    const Body& w = body_named(m, l + "_wheel");
    EXPECT_DOUBLE_EQ(w.mass, kWheelMass);
    ASSERT_EQ(w.collisions.size(), 1u);
    EXPECT_EQ(w.collisions[0].type, GeomType::Cylinder);
    EXPECT_DOUBLE_EQ(w.collisions[0].radius, 0.05);
    EXPECT_DOUBLE_EQ(w.collisions[0].length, 0.015);
    const Body& ul = body_named(m, l + "_upper_leg");
    ASSERT_EQ(ul.collisions.size(), 1u);
    EXPECT_NEAR(ul.collisions[0].size.maxCoeff(), 0.13, 1e-12);
    const Body& ll = body_named(m, l + "_lower_leg");
    ASSERT_EQ(ll.collisions.size(), 1u);
    EXPECT_NEAR(ll.collisions[0].size.maxCoeff(), 0.14, 1e-12);
  }
}

TEST(RobotUrdf, OurInertiasAreThoseOfTheShapes) {
  Model m = load_urdf(kOurs);
  for (const Body& b : m.bodies) {
    Mat3 expected;
    if (b.name.find("hip") != std::string::npos) {
      expected = box_inertia(b.mass, Vec3(0.03, 0.0555, 0.03));  // the bracket, which has no collision shape
    } else {
      ASSERT_EQ(b.collisions.size(), 1u) << b.name;
      const Collision& c = b.collisions[0];
      Mat3 local = c.type == GeomType::Box ? box_inertia(b.mass, c.size) : cylinder_inertia(b.mass, c.radius, c.length);
      expected = c.origin.linear() * local * c.origin.linear().transpose();
      EXPECT_LT((b.com - c.origin.translation()).norm(), 1e-12) << b.name << ": centre of mass at the shape's centre";
    }
    EXPECT_LT((b.inertia - expected).norm(), 1e-9 * expected.norm()) << b.name;
  }
}

TEST(RobotUrdf, AuthorsUrdfLoadsUnchangedWithItsMeshes) {
  if (!std::filesystem::exists(kAuthors)) GTEST_SKIP() << "authors' URDF not found at " << kAuthors;
  Model m = load_urdf(kAuthors);
  EXPECT_EQ(m.bodies.size(), 17u);
  EXPECT_EQ(m.joints.size(), 16u);
  EXPECT_NEAR(m.total_mass(), kTotalMass, 1e-9);
  EXPECT_TRUE(m.has_meshes());
  const Body& base = body_named(m, "base");
  ASSERT_EQ(base.collisions.size(), 1u);
  ASSERT_EQ(base.collisions[0].type, GeomType::Mesh);
  EXPECT_EQ(base.collisions[0].mesh->triangle_count(), 12u);
  EXPECT_EQ(base.collisions[0].mesh->vertices.size(), 8u * 3u);  // shared corners of the box
  EXPECT_EQ(body_named(m, "FRW").collisions.at(0).mesh->triangle_count(), 136u);
  // Off-centre centre of mass and a full (non-diagonal) inertia tensor are kept.
  EXPECT_GT(base.com.norm(), 0.3);
  EXPECT_NE(base.inertia(1, 2), 0.0);
  JointMap map = joint_map(m);
  EXPECT_TRUE(map.wheely);
  EXPECT_EQ(map.names[0], "FLHU");
  EXPECT_EQ(map.names[15], "BRW");
  EXPECT_EQ(m.joint_index("fr_hl"), m.joint_index("FRHL"));
}

TEST(RobotUrdf, FixedJointsMergeMassCentreAndInertia) {
  const std::string xml =
      "<robot name='t'><link name='a'><inertial><mass value='2'/>"
      "<inertia ixx='0.1' ixy='0' ixz='0' iyy='0.2' iyz='0' izz='0.3'/></inertial>"
      "<collision><geometry><sphere radius='0.1'/></geometry></collision></link>"
      "<link name='b'><inertial><origin xyz='0 0 0.1'/><mass value='1'/>"
      "<inertia ixx='0.01' ixy='0' ixz='0' iyy='0.01' iyz='0' izz='0.01'/></inertial>"
      "<collision><origin xyz='0 0 0.1'/><geometry><box size='0.1 0.1 0.1'/></geometry></collision></link>"
      "<joint name='f' type='fixed'><parent link='a'/><child link='b'/><origin xyz='1 0 0' rpy='0 0 1.5707963267948966'/></joint>"
      "</robot>";
  Model m = parse_urdf(xml, kData, "merge.urdf");
  ASSERT_EQ(m.bodies.size(), 1u);
  EXPECT_TRUE(m.joints.empty());
  const Body& b = m.bodies[0];
  EXPECT_EQ(b.links, (std::vector<std::string>{"a", "b"}));
  EXPECT_DOUBLE_EQ(b.mass, 3.0);
  // Centre: (2 * (0,0,0) + 1 * (1,0,0.1)) / 3.
  EXPECT_NEAR((b.com - Vec3(1.0 / 3, 0, 0.1 / 3)).norm(), 0, 1e-12);
  // Parallel axis about the common centre: each part's own inertia plus m (|d|^2 E - d d^T).
  Mat3 expected = Mat3::Zero();
  expected.diagonal() << 0.1, 0.2, 0.3;
  expected += Mat3::Identity() * 0.01;  // b's isotropic inertia, unchanged by the rotation
  for (auto [mass, c] : {std::pair{2.0, Vec3(0, 0, 0)}, std::pair{1.0, Vec3(1, 0, 0.1)}}) {
    Vec3 d = c - b.com;
    expected += mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }
  EXPECT_LT((b.inertia - expected).norm(), 1e-12);
  ASSERT_EQ(b.collisions.size(), 2u);
  EXPECT_EQ(b.collisions[1].link, "b");
  // b's box sits at (1, 0, 0.1) in a's frame, turned 90 deg about z.
  EXPECT_LT((b.collisions[1].origin.translation() - Vec3(1, 0, 0.1)).norm(), 1e-12);
  EXPECT_NEAR(b.collisions[1].origin.linear()(1, 0), 1.0, 1e-12);
}

TEST(RobotUrdf, RotatedInertialFrameIsExpressedInTheLinkFrame) {
  const std::string xml = one_link(
      "<inertial><origin xyz='0.1 0.2 0.3' rpy='0 0 1.5707963267948966'/><mass value='1'/>"
      "<inertia ixx='0.01' ixy='0' ixz='0' iyy='0.02' iyz='0' izz='0.025'/></inertial>");
  Model m = parse_urdf(xml, kData, "rot.urdf");
  const Body& b = m.bodies[0];
  EXPECT_LT((b.com - Vec3(0.1, 0.2, 0.3)).norm(), 1e-12);
  // Turned 90 deg about z, the x and y principal moments swap.
  EXPECT_NEAR(b.inertia(0, 0), 0.02, 1e-12);
  EXPECT_NEAR(b.inertia(1, 1), 0.01, 1e-12);
  EXPECT_NEAR(b.inertia(2, 2), 0.025, 1e-12);
}

TEST(RobotUrdf, MeshesLoadRelativeToTheFileInBothStlFlavours) {
  Model m = load_urdf(kData + "/mesh_box.urdf");
  const Body& b = m.bodies[0];
  ASSERT_EQ(b.collisions.size(), 2u);
  for (const Collision& c : b.collisions) {
    ASSERT_EQ(c.type, GeomType::Mesh);
    EXPECT_EQ(c.mesh->triangle_count(), 4u);
    EXPECT_EQ(c.mesh->vertices.size(), 4u * 3u) << "duplicate corners are shared";
    double maxc = 0;
    for (double v : c.mesh->vertices) maxc = std::max(maxc, v);
    EXPECT_DOUBLE_EQ(maxc, 0.1 * static_cast<double>(1.0f)) << "scale applied";
  }
}

TEST(RobotUrdf, CapsulesAreSupported) {
  Model m = parse_urdf(one_link(kGoodInertial,
                                "<collision><geometry><capsule radius='0.02' length='0.1'/></geometry></collision>"
                                "<collision><geometry><cylinder radius='0.03' length='0.2'/></geometry></collision>"),
                       kData, "caps.urdf");
  ASSERT_EQ(m.bodies[0].collisions.size(), 2u);
  EXPECT_EQ(m.bodies[0].collisions[0].type, GeomType::Capsule);
  EXPECT_DOUBLE_EQ(m.bodies[0].collisions[0].radius, 0.02);
  EXPECT_DOUBLE_EQ(m.bodies[0].collisions[0].length, 0.1);
  EXPECT_EQ(m.bodies[0].collisions[1].type, GeomType::Cylinder);
}

TEST(RobotUrdf, ForwardKinematicsOfAHingeAndASlider) {
  const std::string xml =
      "<robot name='t'><link name='a'>" + kGoodInertial + "</link><link name='b'>" + kGoodInertial +
      "</link><link name='c'>" + kGoodInertial +
      "</link><joint name='h' type='revolute'><parent link='a'/><child link='b'/><origin xyz='0 0 1'/>"
      "<axis xyz='0 0 2'/><limit lower='-3' upper='3' effort='1' velocity='1'/></joint>"
      "<joint name='s' type='prismatic'><parent link='b'/><child link='c'/><origin xyz='1 0 0'/>"
      "<axis xyz='1 0 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
  Model m = parse_urdf(xml, kData, "fk.urdf");
  ASSERT_EQ(m.joints.size(), 2u);
  EXPECT_EQ(m.joints[0].axis, Vec3(0, 0, 1)) << "axis normalised";
  std::vector<Transform> fk = m.forward_kinematics({M_PI / 2, 0.5});
  // Turning the hinge 90 deg about z swings c's slider (1 + 0.5 along b's x) onto the y axis.
  EXPECT_LT((fk[2].translation() - Vec3(0, 1.5, 1)).norm(), 1e-12);
}

TEST(RobotUrdf, BadUrdfsStopWithOneLineNamingTheElement) {
  struct Case {
    std::string xml, expect;
  };
  const std::vector<Case> cases = {
      {"<robot name='t'><link name='x'>", "bad.urdf: "},
      {one_link("<inertial><mass value='0'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial>"),
       "link 'body': mass 0 with a non-zero inertia"},
      {one_link("<inertial><mass value='0'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0'/></inertial>"),
       "link 'body': no mass (no <inertial>, and nothing with mass is fixed to it): the root is a rigid body and needs mass"},
      {one_link("<inertial><mass value='1'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0'/></inertial>"),
       "link 'body': inertia is not positive definite (principal moments 0, 0, 0)"},
      {one_link("<inertial><mass value='-1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial>"),
       "link 'body': mass must be positive, got -1"},
      {one_link("<inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='-1' iyz='0' izz='1'/></inertial>"),
       "link 'body': inertia has a negative principal moment (principal moments -1, 1, 1)"},
      {one_link("<inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='3'/></inertial>"),
       "link 'body': inertia is physically impossible"},
      {one_link("<inertial><mass value='1'/><inertia ixx='1' ixy='2' ixz='0' iyy='1' iyz='0' izz='1'/></inertial>"),
       "negative principal moment"},
      {one_link(""), "link 'body': no mass"},
      {one_link(kGoodInertial, "<collision><geometry><mesh filename='nowhere.stl'/></geometry></collision>"),
       "link 'body': collision mesh 'nowhere.stl': file not found"},
      {one_link(kGoodInertial, "<collision><geometry><mesh filename='package:///m.stl'/></geometry></collision>"),
       "link 'body': collision mesh 'package:///m.stl': expected package://PACKAGE/PATH"},
      {"<robot name='t' xmlns:xacro='http://www.ros.org/wiki/xacro'>\n<xacro:property name='m' value='1'/></robot>",
       "bad.urdf: line 2: <xacro:property>: a xacro file, not a URDF: expand it first"},
      {"<robot name='t'><link name='a'>" + kGoodInertial + "</link><link name='b'/><joint name='j' type='continuous'>"
       "<parent link='a'/><child link='b'/></joint></robot>",
       "link 'b': no mass (no <inertial>, and nothing with mass is fixed to it): moved by joint 'j', it is a rigid body"},
      {one_link(kGoodInertial, "<collision><geometry><mesh filename='pendulum.urdf'/></geometry></collision>"),
       "only STL meshes are supported"},
      {one_link(kGoodInertial, "<collision><geometry><box size='0 1 1'/></geometry></collision>"),
       "box size x must be a positive number, got 0"},
      {one_link(kGoodInertial, "<collision><geometry><sphere radius='-1'/></geometry></collision>"),
       "sphere radius must be a positive number"},
      {two_links("floating", ""), "joint 'j': type 'floating' is not supported"},
      {two_links("planar", "<limit lower='0' upper='1' effort='1' velocity='1'/>"), "joint 'j': type 'planar' is not supported"},
      {two_links("revolute", ""), "limits"},
      {two_links("revolute", "<limit lower='1' upper='-1' effort='1' velocity='1'/>"), "joint 'j': limit lower 1 is above upper -1"},
      {two_links("revolute", "<axis xyz='0 0 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/>"),
       "joint 'j': axis must be a non-zero finite vector"},
      {two_links("revolute", "<limit lower='-1' upper='1' effort='-1' velocity='1'/>"), "limit effort must be zero or positive"},
      {two_links("continuous", "<dynamics damping='0.1' friction='0.2'/>"), "joint 'j': dynamics friction 0.2 is not supported"},
      {two_links("continuous", "<mimic joint='j'/>"), "joint 'j': <mimic> is not supported"},
      {"<robot name='t'><link name='world'/><link name='b'>" + kGoodInertial +
           "</link><joint name='j' type='fixed'><parent link='world'/><child link='b'/></joint></robot>",
       "joint 'j': a fixed joint to 'world' is not supported"},
  };
  for (const Case& c : cases) {
    std::string e = error_of(c.xml);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nexpected: " << c.expect << "\nfor: " << c.xml;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_EQ(e.rfind("bad.urdf: ", 0), 0u) << e;
  }
}

TEST(RobotUrdf, MissingOrUnreadableFilesAreErrors) {
  try {
    load_urdf(kData + "/no_such.urdf");
    FAIL();
  } catch (const wh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such.urdf: cannot open a URDF file"), std::string::npos);
  }
  try {
    load_urdf(kData);
    FAIL();
  } catch (const wh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos);
  }
  LoadOptions no_meshes;
  no_meshes.allow_meshes = false;
  try {
    load_urdf(kData + "/mesh_box.urdf", no_meshes);
    FAIL();
  } catch (const wh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("meshes are not allowed here"), std::string::npos);
  }
}

TEST(RobotUrdf, LinkWithTwoParentsOrACycleIsAnErrorNotAStackOverflow) {
  const std::string link = [] {
    return std::string("<inertial><mass value='1'/><inertia ixx='0.01' ixy='0' ixz='0' iyy='0.01' iyz='0' izz='0.01'/>") +
           "</inertial>";
  }();
  auto joint = [](const std::string& name, const std::string& parent, const std::string& child) {
    return "<joint name='" + name + "' type='continuous'><parent link='" + parent + "'/><child link='" + child +
           "'/></joint>";
  };
  // c hangs under both a and b.
  std::string two_parents = "<robot name='t'><link name='a'>" + link + "</link><link name='b'>" + link +
                            "</link><link name='c'>" + link + "</link>" + joint("ab", "a", "b") + joint("ac", "a", "c") +
                            joint("bc", "b", "c") + "</robot>";
  std::string e = error_of(two_parents);
  EXPECT_NE(e.find("link 'c' has two parents (joints 'ac' and 'bc')"), std::string::npos) << e;
  EXPECT_EQ(e.rfind("bad.urdf: ", 0), 0u) << e;
  // b -> c -> d -> b under the root a.
  std::string cycle = "<robot name='t'><link name='a'>" + link + "</link><link name='b'>" + link + "</link><link name='c'>" +
                      link + "</link><link name='d'>" + link + "</link>" + joint("ab", "a", "b") + joint("bc", "b", "c") +
                      joint("cd", "c", "d") + joint("db", "d", "b") + "</robot>";
  e = error_of(cycle);
  EXPECT_NE(e.find("has two parents"), std::string::npos) << e;
  // A fixed joint closing the loop is merged, so it must be caught as well.
  std::string fixed_cycle = "<robot name='t'><link name='a'>" + link + "</link><link name='b'>" + link + "</link>" +
                            "<joint name='ab' type='fixed'><parent link='a'/><child link='b'/></joint>" +
                            "<joint name='ba' type='fixed'><parent link='b'/><child link='a'/></joint></robot>";
  e = error_of(fixed_cycle);
  EXPECT_EQ(e, "bad.urdf: joint 'ba': its child, link 'a', is above its parent: the joints form a cycle");
  // A joint from a link to itself (urdfdom linked the link to itself, and the cycle was never freed); found by
  // fuzzing, where urdfdom then failed on another joint (fuzz/corpus/urdf/self-joint-leak.urdf).
  std::string self = "<robot name='t'><link name='a'>" + link + "</link><link name='b'>" + link + "</link>" +
                     joint("ab", "a", "b") + joint("bb", "b", "b") + joint("zz", "b", "nowhere") + "</robot>";
  EXPECT_EQ(error_of(self), "bad.urdf: joint 'bb': its child is its parent, link 'b': the joints form a cycle");
}

// TinyXML steps over a UTF-8 character by its first byte's length: the fuzzed file that ended in "\xed" "0" made it
// read past the text (an ASan report; fuzz/corpus/urdf/cut-utf8.urdf). Text that is not UTF-8 is refused first.
TEST(RobotUrdf, TextThatIsNotUtf8IsRefusedBeforeTheXmlIsParsed) {
  EXPECT_EQ(error_of("<robot name='t'>\n<link name='a'>\n  <inertial>\n    \xed" "0"),
            "bad.urdf: line 4: byte 0xED is not UTF-8 text: expected a URDF in UTF-8");
  EXPECT_EQ(error_of("<robot name='t'>\n<!-- 10 \xb0" "C -->\n</robot>"),
            "bad.urdf: line 2: byte 0xB0 is not UTF-8 text: expected a URDF in UTF-8");
  EXPECT_EQ(error_of(std::string("<robot name='t'>\0</robot>", 24)),
            "bad.urdf: line 1: byte 0x00 (NUL) is not UTF-8 text: expected a URDF in UTF-8");
  // UTF-8 in a comment is text like any other.
  EXPECT_EQ(error_of("<robot name='t'>\n<!-- 10 \xc2\xb0" "C -->\n</robot>").find("UTF-8"), std::string::npos);
}

TEST(RobotUrdf, MalformedXmlAndBadNumbersNameTheLineAndElement) {
  EXPECT_EQ(error_of("<robot name='t'>\n<link name='a'>\n<inertial></link>\n</robot>"),
            "bad.urdf: line 3, column 11: malformed XML (Error reading end tag.)");
  EXPECT_EQ(error_of("<robot name='t'>\n<link name='body'><inertial>\n<mass value='heavy'/></inertial></link></robot>"),
            "bad.urdf: line 3: <mass value=\"heavy\">: 'heavy' is not a number");
  EXPECT_EQ(error_of("<robot name='t'><link name='body'><inertial><mass value='nan'/></inertial></link></robot>"),
            "bad.urdf: line 1: <mass value=\"nan\">: 'nan' is not a finite number");
  EXPECT_EQ(error_of(one_link(kGoodInertial, "<collision><geometry><box size='1 1'/></geometry></collision>")),
            "bad.urdf: line 1: <box size=\"1 1\">: expected 3 numbers, got 2");
  EXPECT_EQ(error_of("<model/>"), "bad.urdf: expected a <robot> element at the top of the URDF");
}

namespace {

const std::string kRos = kData + "/ros";
const std::string kQuadwheel = kRos + "/quadwheel_description/urdf/quadwheel.urdf";

// The ROS-style test robot, its package found through the given directories only.
Model load_quadwheel(const std::vector<std::string>& package_paths = {kRos}) {
  LoadOptions o;
  o.package_paths = package_paths;
  o.ros_package_path = false;
  return load_urdf(kQuadwheel, o);
}

Mat3 diag(double x, double y, double z) { return Vec3(x, y, z).asDiagonal(); }

// A point mass m at c, as an inertia about the point o: m (|d|^2 E - d d^T).
Mat3 shifted(double m, const Vec3& c, const Vec3& o) {
  Vec3 d = c - o;
  return m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
}

}  // namespace

TEST(RobotUrdf, RosStyleRobotLoadsWithFixedLinksMergedAndMasslessFramesKept) {
  Model m = load_quadwheel();
  EXPECT_EQ(m.name, "quadwheel");
  // 26 links: the base with 5 links fixed to it (footprint, IMU, lidar, camera and its optical frame) is one body,
  // each leg's hip, thigh, calf (with its foot frame) and wheel are 4 more: 17 bodies, 16 moving joints.
  EXPECT_EQ(m.frames.size(), 26u);
  ASSERT_EQ(m.bodies.size(), 17u);
  EXPECT_EQ(m.joints.size(), 16u);
  EXPECT_DOUBLE_EQ(m.total_mass(), 6.0 + 0.3 + 4 * (0.5 + 0.8 + 0.15 + 0.3));
  EXPECT_NEAR(m.total_mass(), 13.3, 1e-12);
  EXPECT_TRUE(m.has_meshes());

  // The root is the massless base_footprint; base_link (0.48 m up) and the lidar bring the mass.
  const Body& base = m.bodies[0];
  EXPECT_EQ(base.name, "base_footprint");
  EXPECT_EQ(base.links, (std::vector<std::string>{"base_footprint", "base_link", "camera_link", "camera_optical_frame",
                                                  "imu_link", "lidar_link"}));
  EXPECT_DOUBLE_EQ(base.mass, 6.3);
  const Vec3 base_c(0.01, 0, 0.48 + 0.005), lidar_c(0.15, 0, 0.48 + 0.08 + 0.02);
  const Vec3 c = (6.0 * base_c + 0.3 * lidar_c) / 6.3;
  EXPECT_LT((base.com - c).norm(), 1e-15);
  EXPECT_NEAR(base.com.x(), 0.105 / 6.3, 1e-15);
  EXPECT_NEAR(base.com.z(), 3.084 / 6.3, 1e-15);
  // base_link's own tensor (with its ixz), the lidar's turned 90 deg about z (x and y moments swap), each moved to
  // the common centre of mass.
  Mat3 base_I = diag(0.025, 0.085, 0.095);
  base_I(0, 2) = base_I(2, 0) = 0.001;
  const Mat3 expected = base_I + shifted(6.0, base_c, c) + diag(0.0002, 0.0001, 0.00015) + shifted(0.3, lidar_c, c);
  EXPECT_LT((base.inertia - expected).norm(), 1e-15);
  EXPECT_NEAR(base.inertia(0, 2), 0.001 - 6.0 * (0.01 - c.x()) * (base_c.z() - c.z()) - 0.3 * (0.15 - c.x()) * (lidar_c.z() - c.z()),
              1e-15);

  // Collision shapes keep their places: the base mesh (a 0.4 x 0.2 x 0.1 box, 12 triangles on 8 corners) at
  // base_link, the lidar's cylinder 2 cm above the lidar, the camera's box pitched down 0.5 rad.
  ASSERT_EQ(base.collisions.size(), 3u);
  const Collision& mesh = base.collisions[0];
  EXPECT_EQ(mesh.link, "base_link");
  ASSERT_EQ(mesh.type, GeomType::Mesh);
  EXPECT_EQ(mesh.mesh->triangle_count(), 12u);
  EXPECT_EQ(mesh.mesh->vertices.size(), 8u * 3u);
  EXPECT_EQ(mesh.mesh->path, kRos + "/quadwheel_description/meshes/collision/base_collision.stl");
  EXPECT_LT((mesh.origin.translation() - Vec3(0, 0, 0.48)).norm(), 1e-15);
  const Collision& camera = base.collisions[1];
  EXPECT_EQ(camera.link, "camera_link");
  EXPECT_EQ(camera.type, GeomType::Box);
  EXPECT_LT((camera.origin.translation() - Vec3(0.215, 0, 0.5)).norm(), 1e-15);
  EXPECT_LT((camera.origin.linear() - Eigen::AngleAxisd(0.5, Vec3::UnitY()).toRotationMatrix()).norm(), 1e-15);
  const Collision& lidar = base.collisions[2];
  EXPECT_EQ(lidar.link, "lidar_link");
  EXPECT_EQ(lidar.type, GeomType::Cylinder);
  EXPECT_DOUBLE_EQ(lidar.radius, 0.04);
  EXPECT_LT((lidar.origin.translation() - lidar_c).norm(), 1e-15);
  EXPECT_LT((lidar.origin.linear() * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 1e-15) << "still upright";

  // Massless links stay as frames: the IMU where its joint puts it, the camera's optical frame looking forward and
  // 0.5 rad down (its z axis), each foot at the end of its calf.
  const Frame& imu = m.frames.at(m.frame_index("imu_link"));
  EXPECT_EQ(imu.body, 0);
  EXPECT_LT((imu.origin.translation() - Vec3(-0.02, 0, 0.51)).norm(), 1e-15);
  const Frame& optical = m.frames.at(m.frame_index("camera_optical_frame"));
  EXPECT_LT((optical.origin.linear() * Vec3::UnitZ() - Vec3(std::cos(0.5), 0, -std::sin(0.5))).norm(), 1e-15);
  const Frame& foot = m.frames.at(m.frame_index("FL_foot"));
  EXPECT_EQ(foot.body, m.body_index("FL_calf"));
  EXPECT_LT((foot.origin.translation() - Vec3(0, 0, -0.2)).norm(), 1e-15);
  EXPECT_EQ(body_named(m, "FL_calf").links, (std::vector<std::string>{"FL_calf", "FL_foot"}));
  EXPECT_DOUBLE_EQ(body_named(m, "FL_calf").mass, 0.15) << "the foot frame adds nothing";

  // Standing straight (every joint 0), each wheel (r 0.08, axle along y) touches the ground under the footprint.
  std::vector<Transform> fk = m.forward_kinematics(std::vector<double>(16, 0.0));
  for (const char* leg : {"FL", "FR", "RL", "RR"}) {
    const int w = m.body_index(std::string(leg) + "_wheel");
    const Body& wheel = m.bodies[w];
    EXPECT_DOUBLE_EQ(wheel.mass, 0.3);
    ASSERT_EQ(wheel.collisions.size(), 1u);
    EXPECT_DOUBLE_EQ(wheel.collisions[0].radius, 0.08);
    EXPECT_LT(((fk[w] * wheel.collisions[0].origin).linear() * Vec3::UnitZ()).cross(Vec3::UnitY()).norm(), 1e-15);
    EXPECT_NEAR((fk[w] * wheel.collisions[0].origin).translation().z() - 0.08, 0, 1e-15) << leg;
    EXPECT_NEAR(std::abs(fk[w].translation().y()), 0.1 + 0.08 + 0.03, 1e-15) << leg;
  }
  const int hip = m.joint_index("FL_hip_joint");
  ASSERT_GE(hip, 0);
  EXPECT_DOUBLE_EQ(m.joints[hip].damping, 0.01);
  EXPECT_DOUBLE_EQ(m.joints[hip].effort, 23.7);
  EXPECT_EQ(m.joints[m.joint_index("RR_wheel_joint")].type, JointType::Continuous);
}

TEST(RobotUrdf, PackageUrisResolveThroughThePackagePathThenRosPackagePath) {
  const std::string want = kRos + "/quadwheel_description/meshes/x.stl";
  EXPECT_EQ(resolve_package_uri("package://quadwheel_description/meshes/x.stl", {kData, kRos}), want)
      << "the first directory holding the package";
  EXPECT_EQ(resolve_package_uri("package://quadwheel_description/meshes/x.stl", {kRos + "/quadwheel_description/"}), want)
      << "a directory that is the package";
  const std::string e = [&] {
    try {
      resolve_package_uri("package://nowhere_description/m.stl", {kData, kRos});
    } catch (const wh::Error& err) {
      return std::string(err.what());
    }
    return std::string();
  }();
  EXPECT_EQ(e, "'package://nowhere_description/m.stl': package 'nowhere_description' not found in " + kData + ":" + kRos +
                   " (looked for DIR/nowhere_description, DIR/share/nowhere_description and a DIR named nowhere_description)");
  EXPECT_THROW(resolve_package_uri("package://quadwheel_description", {kRos}), wh::Error) << "no path in the package";

  // $ROS_PACKAGE_PATH comes after the options' directories, empty entries skipped; it can be switched off.
  ::setenv("ROS_PACKAGE_PATH", ("/nonexistent::" + kRos).c_str(), 1);
  LoadOptions o;
  o.package_paths = {"/first"};
  EXPECT_EQ(package_search_path(o), (std::vector<std::string>{"/first", "/nonexistent", kRos}));
  EXPECT_EQ(load_urdf(kQuadwheel).total_mass(), load_quadwheel().total_mass()) << "found through the environment";
  o.ros_package_path = false;
  EXPECT_EQ(package_search_path(o), (std::vector<std::string>{"/first"}));
  ::unsetenv("ROS_PACKAGE_PATH");
}

TEST(RobotUrdf, UnresolvedOrMissingMeshesNameTheLinkAndTheFile) {
  auto error = [](const std::vector<std::string>& dirs, const std::string& urdf = kQuadwheel) {
    try {
      LoadOptions o;
      o.package_paths = dirs;
      o.ros_package_path = false;
      load_urdf(urdf, o);
    } catch (const wh::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error({}), kQuadwheel + ": link 'base_link': collision mesh 'package://quadwheel_description/meshes/collision/"
                                    "base_collision.stl': package 'quadwheel_description' not found (no package "
                                    "directories: give --package-path DIR or set ROS_PACKAGE_PATH)");
  // The package is there but not the file: the message names both.
  const std::string dir = std::filesystem::temp_directory_path() / ("wheely_pkg_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir + "/quadwheel_description/urdf");
  std::filesystem::copy_file(kQuadwheel, dir + "/quadwheel_description/urdf/quadwheel.urdf");
  EXPECT_EQ(error({dir}, dir + "/quadwheel_description/urdf/quadwheel.urdf"),
            dir + "/quadwheel_description/urdf/quadwheel.urdf: link 'base_link': collision mesh 'package://"
                  "quadwheel_description/meshes/collision/base_collision.stl': file not found (" + dir +
                  "/quadwheel_description/meshes/collision/base_collision.stl)");
  std::filesystem::remove_all(dir);
}

TEST(RobotUrdf, MasslessAndPointMassLinksMergeIntoTheirBody) {
  // A zero-mass, zero-inertia sensor and a point-mass battery (no rotational inertia of its own) fixed to a box.
  const std::string xml =
      "<robot name='t'><link name='a'>" + kGoodInertial + "</link>"
      "<link name='imu'><inertial><mass value='0'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0'/>"
      "</inertial></link><link name='battery'><inertial><mass value='1'/>"
      "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0'/></inertial></link>"
      "<joint name='imu_joint' type='fixed'><parent link='a'/><child link='imu'/><origin xyz='5 5 5'/></joint>"
      "<joint name='battery_joint' type='fixed'><parent link='a'/><child link='battery'/><origin xyz='0 0 -0.2'/></joint>"
      "</robot>";
  Model m = parse_urdf(xml, kData, "t.urdf");
  ASSERT_EQ(m.bodies.size(), 1u);
  const Body& b = m.bodies[0];
  EXPECT_DOUBLE_EQ(b.mass, 2);
  EXPECT_LT((b.com - Vec3(0, 0, -0.1)).norm(), 1e-15) << "the IMU's place does not move the centre";
  // 0.01 each way, plus 1 kg at 0.1 m from the centre for each of the two parts, about x and y.
  EXPECT_LT((b.inertia - diag(0.01 + 0.02, 0.01 + 0.02, 0.01)).norm(), 1e-15);
  EXPECT_LT((m.frames.at(m.frame_index("imu")).origin.translation() - Vec3(5, 5, 5)).norm(), 1e-15);
}

TEST(RobotUrdf, DeeplyNestedXmlIsRefusedBeforeItIsParsed) {
  // 10,000 nested elements overflowed TinyXML's recursion (a segmentation fault, no message); 5,000 did not.
  for (int depth : {5000, 10000, 100000}) {
    std::string xml = "<robot name='t'>\n";
    for (int i = 0; i < depth; ++i) xml += "<a>";
    for (int i = 0; i < depth; ++i) xml += "</a>";
    xml += "</robot>";
    EXPECT_EQ(error_of(xml), "bad.urdf: line 2: elements nested more than 100 deep: not a robot this loader reads (a "
                             "URDF nests about 5)")
        << depth;
  }
  // Unclosed, the same; tags inside comments, CDATA and attribute values are not elements.
  std::string unclosed = "<robot name='t'>";
  for (int i = 0; i < 200; ++i) unclosed += "<b>";
  EXPECT_NE(error_of(unclosed).find("nested more than 100 deep"), std::string::npos);
  std::string quiet;
  for (int i = 0; i < 150; ++i) quiet += "<c>";
  const std::string xml = "<robot name='t'><!-- " + quiet + " --><![CDATA[" + quiet + "]]><link name='" + quiet +
                          "'>" + kGoodInertial + "</link></robot>";
  EXPECT_EQ(parse_urdf(xml, kData, "ok.urdf").bodies.size(), 1u);
  // 100 levels load (their elements unknown to URDF, so ignored).
  std::string deep = "<robot name='t'><link name='body'>" + kGoodInertial;
  for (int i = 0; i < 98; ++i) deep += "<x>";
  for (int i = 0; i < 98; ++i) deep += "</x>";
  EXPECT_EQ(parse_urdf(deep + "</link></robot>", kData, "ok.urdf").bodies.size(), 1u);
}

TEST(RobotUrdf, ShapesWithoutTheirSizeAndGeometryWithoutAShapeAreRefused) {
  struct Case {
    std::string collision, expect;
  };
  const std::vector<Case> cases = {
      {"<collision><geometry><box/></geometry></collision>", "bad.urdf: line 1: <box>: no 'size' attribute"},
      {"<collision><geometry><cylinder length='1'/></geometry></collision>",
       "bad.urdf: line 1: <cylinder>: no 'radius' attribute: expected <cylinder radius=... length=...>"},
      {"<collision><geometry><cylinder radius='1'/></geometry></collision>", "<cylinder>: no 'length' attribute"},
      {"<collision><geometry><capsule radius='1'/></geometry></collision>", "<capsule>: no 'length' attribute"},
      {"<collision><geometry><sphere/></geometry></collision>", "<sphere>: no 'radius' attribute"},
      {"<collision><geometry/></collision>",
       "bad.urdf: line 1: <geometry>: no shape: expected one of <box>, <cylinder>, <capsule>, <sphere> or <mesh>"},
      {"<visual><geometry><cone radius='1'/></geometry></visual>", "<geometry>: no shape"},
      // No <geometry> at all: urdfdom dropped the collision, and the link collided with nothing.
      {"<collision><origin xyz='0 0 0'/></collision>",
       "bad.urdf: line 1: <collision>: no <geometry>: expected a <geometry> holding one of <box>, <cylinder>"},
      {"<visual/>", "bad.urdf: line 1: <visual>: no <geometry>"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(one_link(kGoodInertial, c.collision));
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nexpected: " << c.expect;
  }
}

TEST(RobotUrdf, SizesMassesAndInertiasPastODEsRangeAreRefused) {
  // Each of these made ODE abort (exit 134) once a program stepped the robot.
  const std::string inertia = "<inertia ixx='0.01' ixy='0' ixz='0' iyy='0.01' iyz='0' izz='0.01'/>";
  struct Case {
    std::string xml, expect;
  };
  const std::vector<Case> cases = {
      {one_link("<inertial><mass value='1e200'/>" + inertia + "</inertial>"),
       "bad.urdf: line 1: <mass value=\"1e200\">: '1e200' is beyond 10000 kg, the largest this loader simulates "
       "(docs/formats.md)"},
      {one_link(kGoodInertial, "<collision><geometry><box size='1e4 0.03 0.03'/></geometry></collision>"),
       "<box size=\"1e4 0.03 0.03\">: '1e4' is beyond 100 m"},
      {one_link(kGoodInertial, "<collision><geometry><sphere radius='1e308'/></geometry></collision>"),
       "<sphere radius=\"1e308\">: '1e308' is beyond 100 m"},
      {two_links("continuous", "<origin xyz='1e308 0 0'/>"), "<origin xyz=\"1e308 0 0\">: '1e308' is beyond 100 m"},
      {one_link("<inertial><mass value='1'/><inertia ixx='1e9' ixy='0' ixz='0' iyy='1e9' iyz='0' izz='1e9'/>"
                "</inertial>"),
       "<inertia ixx=\"1e9\">: '1e9' is beyond 1e+08 kg m^2"},
      {two_links("prismatic", "<limit lower='0' upper='1e6' effort='1' velocity='1'/>"),
       "joint 'j': limits lower 0, upper 1e+06: a slider's travel is at most 100 m each way here"},
      {one_link("<inertial><mass value='1e-12'/><inertia ixx='1e-20' ixy='0' ixz='0' iyy='1e-20' iyz='0' "
                "izz='1e-20'/></inertial>"),
       "link 'body': mass 1e-12 kg is below 1e-06 kg, the lightest moving body this loader simulates"},
      {one_link("<inertial><mass value='1'/><inertia ixx='1e-18' ixy='0' ixz='0' iyy='1e-18' iyz='0' "
                "izz='1e-18'/></inertial>"),
       "link 'body': inertia has a principal moment of 1e-18 kg m^2, below 1e-12 kg m^2"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.xml);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nexpected: " << c.expect;
    EXPECT_EQ(e.rfind("bad.urdf: ", 0), 0u) << e;
  }
  // The bounds themselves load: a 10 t link with a 100 m box, a joint origin 100 m out, a milligram body.
  const std::string heavy =
      "<inertial><mass value='1e4'/><inertia ixx='1e8' ixy='0' ixz='0' iyy='1e8' iyz='0' izz='1e8'/></inertial>"
      "<collision><geometry><box size='100 100 100'/></geometry></collision>";
  const Model m = parse_urdf("<robot name='t'><link name='a'>" + heavy + "</link><link name='b'>" + kGoodInertial +
                                 "</link><joint name='j' type='continuous'><origin xyz='-100 100 0'/><parent link='a'/>"
                                 "<child link='b'/></joint></robot>",
                             kData, "ok.urdf");
  EXPECT_DOUBLE_EQ(m.bodies[0].mass, 1e4);
  EXPECT_DOUBLE_EQ(m.joints[0].origin.translation().x(), -100);
  EXPECT_NO_THROW(parse_urdf(one_link("<inertial><mass value='1e-6'/><inertia ixx='1e-12' ixy='0' ixz='0' "
                                      "iyy='1e-12' iyz='0' izz='1e-12'/></inertial>"),
                             kData, "ok.urdf"));
}

TEST(RobotUrdf, AHugeValueIsEchoedCutToEightyCharacters) {
  const std::string huge(100000, '9');
  const std::string e = error_of(one_link("<inertial><mass value='" + huge + "x'/></inertial>"));
  EXPECT_LT(e.size(), 400u) << e.size();
  EXPECT_NE(e.find(std::string(80, '9') + "... (100001 bytes)"), std::string::npos) << e.substr(0, 400);
}
