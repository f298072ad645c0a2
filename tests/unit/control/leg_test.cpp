// Leg inverse kinematics against the robot model's own forward kinematics, and the measured leg geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "app/cli.hpp"
#include "control/leg.hpp"
#include "core/error.hpp"
#include "robot/wheely.hpp"

using namespace wh;
using namespace wh::control;

namespace {

const robot::Model& wheely() {
  static const robot::Model m = robot::load_urdf(app::share_path("robots/wheely.urdf"));
  return m;
}

// The wheel centre of leg `l` in the base frame by the model's forward kinematics, legs elsewhere at default.
robot::Vec3 fk_wheel(const LegKinematics& l, double q_hu, double q_hl, double q_k) {
  const robot::Model& m = wheely();
  const robot::JointMap map = robot::joint_map(m);
  std::vector<double> q(m.joints.size(), 0.0);
  for (size_t k = 0; k < map.size(); ++k) q[map.model_joint[k]] = map.default_pos[k];
  q[map.model_joint[l.hu_action()]] = q_hu;
  q[map.model_joint[l.hl_action()]] = q_hl;
  q[map.model_joint[l.k_action()]] = q_k;
  return m.forward_kinematics(q)[l.wheel_body()].translation();
}

}  // namespace

TEST(LegKinematics, MeasuresTheModelsLinks) {
  // robots/wheely.urdf: thigh and shank 0.1 m in the leg plane; the wheel 0.0455 + 0.0255 m outboard of HL.
  for (int leg = 0; leg < kLegCount; ++leg) {
    LegKinematics l(wheely(), leg);
    EXPECT_NEAR(l.thigh_length(), 0.1, 1e-12) << leg_names()[leg];
    EXPECT_NEAR(l.shank_length(), 0.1, 1e-12);
    EXPECT_NEAR(std::fabs(l.lateral_offset()), 0.071, 1e-12);
  }
}

TEST(LegKinematics, DefaultPoseWheelIsTenCentimetresBelowTheHip) {
  for (int leg = 0; leg < kLegCount; ++leg) {
    LegKinematics l(wheely(), leg);
    const robot::Vec3 f = l.foot(l.default_hl(), l.default_k());
    EXPECT_NEAR(f.x(), 0.0, 1e-12) << leg_names()[leg];
    EXPECT_NEAR(f.z(), -0.1, 1e-12);
    // The planar model agrees with the full forward kinematics at the default pose.
    const robot::Vec3 world = l.leg_frame(l.default_hu()) * f;
    EXPECT_LT((world - fk_wheel(l, l.default_hu(), l.default_hl(), l.default_k())).norm(), 1e-12);
    double hl = 0, k = 0;
    ASSERT_TRUE(l.solve(f.x(), f.z(), hl, k));
    EXPECT_NEAR(hl, l.default_hl(), 1e-9);
    EXPECT_NEAR(k, l.default_k(), 1e-9);
  }
}

TEST(LegKinematics, InverseRoundTripsThroughForwardKinematics) {
  for (int leg = 0; leg < kLegCount; ++leg) {
    LegKinematics l(wheely(), leg);
    for (double q_hu : {l.default_hu(), 0.0, 0.3}) {
      const robot::Transform frame = l.leg_frame(q_hu);
      for (double x = -0.08; x <= 0.08 + 1e-9; x += 0.02) {
        for (double z = -0.19; z <= -0.04 + 1e-9; z += 0.01) {
          if (std::hypot(x, z) > 0.195) continue;  // beyond thigh + shank (0.2 m), less a margin
          double hl = 0, k = 0;
          ASSERT_TRUE(l.solve(x, z, hl, k)) << x << " " << z;
          const robot::Vec3 in_leg = frame.inverse() * fk_wheel(l, q_hu, hl, k);
          EXPECT_NEAR(in_leg.x(), x, 1e-6) << leg_names()[leg] << " x " << x << " z " << z;
          EXPECT_NEAR(in_leg.z(), z, 1e-6) << leg_names()[leg] << " x " << x << " z " << z;
          // On the default pose's knee branch: within the URDF joint limits over the gait's workspace.
          if (std::fabs(x) > 0.05 || z < -0.17 || z > -0.08) continue;
          const robot::Model& m = wheely();
          const robot::JointMap map = robot::joint_map(m);
          const robot::Joint& jhl = m.joints[map.model_joint[l.hl_action()]];
          const robot::Joint& jk = m.joints[map.model_joint[l.k_action()]];
          EXPECT_GE(hl, jhl.lower - 1e-12);
          EXPECT_LE(hl, jhl.upper + 1e-12);
          EXPECT_GE(k, jk.lower - 1e-12);
          EXPECT_LE(k, jk.upper + 1e-12);
        }
      }
    }
  }
}

TEST(LegKinematics, ReportsTargetsOutOfReach) {
  LegKinematics l(wheely(), 0);
  double hl = 0, k = 0;
  EXPECT_FALSE(l.solve(0.0, -0.25, hl, k));  // beyond thigh + shank
  // The nearest reachable point: the leg stretched straight toward the target.
  const robot::Vec3 f = l.foot(hl, k);
  EXPECT_NEAR(f.x(), 0.0, 1e-9);
  EXPECT_NEAR(f.z(), -0.2, 1e-9);
}

TEST(LegKinematics, RejectsModelsWithoutWheelyLegs) {
  const robot::Model box = robot::load_urdf(std::string(WHEELY_TEST_DATA) + "/box.urdf");
  EXPECT_THROW(LegKinematics(box, 0), Error);
  EXPECT_THROW(LegKinematics(wheely(), 4), Error);
}
