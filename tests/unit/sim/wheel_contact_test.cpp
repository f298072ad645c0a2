// Wheels on box tops (lib/sim/wheel_contact): a level wheel over a box's top face touches it at the lowest point
// of each end circle with the depth ODE's own collider finds; a tilted wheel's raised end is replaced by where its
// lowest line crosses the face; every case the face alone cannot answer is left to ODE (-1).
#include <gtest/gtest.h>

#include <cmath>

#include <ode/ode.h>

#include "sim/ode_runtime.hpp"
#include "sim/wheel_contact.hpp"

using namespace wh::sim;

namespace {

constexpr double kRadius = 0.1, kLength = 0.04;

// A 2 x 2 x 1 box whose top face is z = 0, and a wheel (axis along y, tilted by `roll` about x) at (x, y, z).
struct Scene {
  dGeomID box, cyl;
  Scene(double x, double y, double z, double roll = 0) {
    ode::ensure_thread();
    box = dCreateBox(nullptr, 2, 2, 1);
    dGeomSetPosition(box, 0, 0, -0.5);
    cyl = dCreateCylinder(nullptr, kRadius, kLength);
    dGeomSetPosition(cyl, x, y, z);
    dMatrix3 R;
    dRFromAxisAndAngle(R, 1, 0, 0, M_PI / 2 + roll);
    dGeomSetRotation(cyl, R);
  }
  ~Scene() {
    dGeomDestroy(box);
    dGeomDestroy(cyl);
  }
};

}  // namespace

TEST(SimWheelContact, LevelWheelTouchesAtBothEndCirclesLikeOdesCollider) {
  Scene s(0.3, -0.2, kRadius - 0.004);
  dContactGeom c[4];
  ASSERT_EQ(collide_cylinder_box_top(s.cyl, s.box, 4, c), 2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(c[i].depth, 0.004, 1e-12);
    EXPECT_NEAR(c[i].pos[0], 0.3, 1e-12);
    EXPECT_NEAR(c[i].pos[2], -0.004, 1e-12);
    EXPECT_EQ(c[i].normal[2], 1);
    EXPECT_EQ(c[i].g1, s.cyl);
    EXPECT_EQ(c[i].g2, s.box);
  }
  EXPECT_NEAR(std::fabs(c[0].pos[1] - c[1].pos[1]), kLength, 1e-12) << "one contact at each end";
  EXPECT_NEAR(0.5 * (c[0].pos[1] + c[1].pos[1]), -0.2, 1e-12);
  // ODE's general collider finds the same deepest penetration.
  dContactGeom o[8];
  const int n = dCollide(s.cyl, s.box, 8, o, sizeof o[0]);
  ASSERT_GT(n, 0);
  double deepest = 0;
  for (int i = 0; i < n; ++i) deepest = std::max(deepest, static_cast<double>(o[i].depth));
  EXPECT_NEAR(deepest, 0.004, 1e-6);
  // One contact allowed: one given.
  EXPECT_EQ(collide_cylinder_box_top(s.cyl, s.box, 1, c), 1);
}

TEST(SimWheelContact, ATiltedWheelsRaisedEndBecomesTheCrossingPoint) {
  // Tilted so that one end's lowest point is 0.004 below the face, the other above it.
  const double roll = 0.2;  // rad
  const double h = 0.5 * kLength;
  // Lowest points of the end circles sit at z - r cos(roll) -+ h sin(roll).
  const double z = kRadius * std::cos(roll) - h * std::sin(roll) + 0.002;
  Scene s(0, 0, z, roll);
  dContactGeom c[4];
  ASSERT_EQ(collide_cylinder_box_top(s.cyl, s.box, 4, c), 2);
  const int deep = c[0].depth > 0 ? 0 : 1;
  EXPECT_NEAR(c[deep].depth, 2 * h * std::sin(roll) - 0.002, 1e-9);
  EXPECT_EQ(c[1 - deep].depth, 0.0);
  EXPECT_NEAR(c[1 - deep].pos[2], 0.0, 1e-12) << "the crossing point lies on the face";
}

TEST(SimWheelContact, CasesTheFaceCannotAnswerGoToOde) {
  dContactGeom c[4];
  {
    Scene s(0, 0, 0.5);  // far above: no contact, answered here
    EXPECT_EQ(collide_cylinder_box_top(s.cyl, s.box, 4, c), 0);
  }
  {
    Scene s(0.95, 0, 0.09);  // could reach the box's side
    EXPECT_EQ(collide_cylinder_box_top(s.cyl, s.box, 4, c), -1);
  }
  {
    Scene s(0, 0, -0.01);  // centre below the face
    EXPECT_EQ(collide_cylinder_box_top(s.cyl, s.box, 4, c), -1);
  }
  {
    Scene s(0, 0, 0.09, M_PI / 2 - 0.3);  // axis steeper than 30 degrees: standing on an end
    EXPECT_EQ(collide_cylinder_box_top(s.cyl, s.box, 4, c), -1);
  }
  {
    Scene s(0, 0, 0.09);
    dMatrix3 R;
    dRFromAxisAndAngle(R, 0, 0, 1, 0.1);
    dGeomSetRotation(s.box, R);  // a rotated box
    EXPECT_EQ(collide_cylinder_box_top(s.cyl, s.box, 4, c), -1);
  }
}
