// One Wheely leg as a planar two-link chain (thigh HL -> knee K -> wheel centre), measured from the robot model:
// joint origins and axes come from the URDF through forward kinematics, so the gait fits whatever model it drives.
#pragma once
#include <array>
#include <string>

#include "robot/model.hpp"

namespace wh::control {

inline constexpr int kLegCount = 4;
// Leg names in action order: FL, FR, BL, BR.
const std::array<const char*, kLegCount>& leg_names();

// Planar inverse kinematics of one leg. Coordinates are in the leg frame F: the hip link frame moved to the HL
// joint (the HL child frame at q_HL = 0), which turns with the abduction joint HU. The wheel centre always lies
// at the same distance along the HL axis (the HL and K axes are parallel); the other two coordinates are solved.
class LegKinematics {
 public:
  // Measures leg `leg` (0..3 = FL, FR, BL, BR) of a model with Wheely's joints. Throws Error naming the model
  // when the joints are missing or the HL and K axes are not parallel.
  LegKinematics(const robot::Model& model, int leg);

  int leg() const { return leg_; }
  // Action indices (wheely joint order) of this leg's HU, HL, K and wheel joints.
  int hu_action() const { return 3 * leg_; }
  int hl_action() const { return 3 * leg_ + 1; }
  int k_action() const { return 3 * leg_ + 2; }
  int wheel_action() const { return 12 + leg_; }
  int wheel_body() const { return wheel_body_; }
  double thigh_length() const { return l1_; }  // HL axis to K axis, in the plane
  double shank_length() const { return l2_; }  // K axis to the wheel centre, in the plane
  double lateral_offset() const { return axial_; }  // wheel centre along the HL axis in F, m

  // The leg frame F in the base frame for an abduction angle q_hu.
  robot::Transform leg_frame(double q_hu) const;
  // Wheel centre in F for thigh and knee angles (planar forward kinematics, the model's own joint origins).
  robot::Vec3 foot(double q_hl, double q_k) const;
  // Thigh and knee angles that put the wheel centre at (x, z) of F, on the default pose's knee branch, each within
  // pi of its default. Returns false (and the nearest reachable point's angles) when (x, z) is out of reach.
  bool solve(double x, double z, double& q_hl, double& q_k) const;
  // The default pose's thigh and knee angles (the robot's default pose).
  double default_hl() const { return q0_hl_; }
  double default_k() const { return q0_k_; }
  double default_hu() const { return q0_hu_; }

 private:
  int leg_ = 0;
  int hu_joint_ = -1, hl_joint_ = -1, k_joint_ = -1;  // model joint indices
  int wheel_body_ = -1;
  robot::Transform hip_origin_ = robot::Transform::Identity();  // HU's origin in its parent (the base)
  robot::Vec3 hu_axis_ = robot::Vec3::UnitX();
  robot::Transform hl_origin_ = robot::Transform::Identity();   // HL's origin in the hip link
  robot::Vec3 axis_ = robot::Vec3::UnitY();  // HL axis in F
  robot::Vec3 e1_, e2_;                      // in-plane basis of F: e1 along F's x, e2 = axis x e1
  double sigma_ = 1;                         // +1 when the K axis points as the HL axis, else -1
  robot::Vec3 thigh_, shank_;                // knee in F at q_HL = 0; knee to wheel at q_K = 0 (upper-leg axes)
  double l1_ = 0, l2_ = 0, axial_ = 0;
  double thigh_angle_ = 0, shank_angle_ = 0; // planar angles of thigh_ and shank_
  double bend_sign_ = 1;                     // which knee branch the default pose is on
  double q0_hu_ = 0, q0_hl_ = 0, q0_k_ = 0;
  // Rotation of a planar vector by angle a (in the e1, e2 basis).
  static void rotate(double a, double& u, double& v);
};

}  // namespace wh::control
