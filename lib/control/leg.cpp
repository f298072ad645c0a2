// One leg as a planar two-link chain, measured from the robot model: forward and inverse kinematics in its plane.
#include "control/leg.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/math.hpp"
#include "core/error.hpp"
#include "robot/wheely.hpp"

namespace wh::control {

namespace {

// The angle equal to a modulo 2 pi that lies within pi of `near`.
double nearest_turn(double a, double near) {
  return a - 2 * kPi * std::round((a - near) / (2 * kPi));
}
}  // namespace

const std::array<const char*, kLegCount>& leg_names() {
  static const std::array<const char*, kLegCount> names = {"FL", "FR", "BL", "BR"};
  return names;
}

void LegKinematics::rotate(double a, double& u, double& v) {
  const double c = std::cos(a), s = std::sin(a);
  const double nu = c * u - s * v;
  v = s * u + c * v;
  u = nu;
}

LegKinematics::LegKinematics(const robot::Model& model, int leg) : leg_(leg) {
  if (leg < 0 || leg >= kLegCount) throw Error("leg index " + std::to_string(leg) + " out of range 0..3");
  const robot::JointMap map = robot::joint_map(model);
  const std::string where = model.path.empty() ? model.name : model.path;
  if (!map.wheely) throw Error(where + ": the Bezier gait needs Wheely's 16 joints (FL/FR/BL/BR x HU/HL/K/W)");
  hu_joint_ = map.model_joint[hu_action()];
  hl_joint_ = map.model_joint[hl_action()];
  k_joint_ = map.model_joint[k_action()];
  const int w_joint = map.model_joint[wheel_action()];
  const robot::Joint& hu = model.joints[hu_joint_];
  const robot::Joint& hl = model.joints[hl_joint_];
  const robot::Joint& kn = model.joints[k_joint_];
  const robot::Joint& wj = model.joints[w_joint];
  const std::string name = leg_names()[leg];
  if (hu.parent != 0 || hl.parent != hu.child || kn.parent != hl.child || wj.parent != kn.child)
    throw Error(where + ": leg " + name + " is not a chain base -> HU -> HL -> K -> W");
  if (hl.type == robot::JointType::Prismatic || kn.type == robot::JointType::Prismatic ||
      hu.type == robot::JointType::Prismatic)
    throw Error(where + ": leg " + name + ": HU, HL and K must be revolute");
  wheel_body_ = wj.child;
  hip_origin_ = hu.origin;
  hu_axis_ = hu.axis;
  hl_origin_ = hl.origin;
  q0_hu_ = map.default_pos[hu_action()];
  q0_hl_ = map.default_pos[hl_action()];
  q0_k_ = map.default_pos[k_action()];

  // Measure the chain at q = 0 through the model's forward kinematics, in F.
  std::vector<double> q(model.joints.size(), 0.0);
  const std::vector<robot::Transform> frames = model.forward_kinematics(q);
  const robot::Transform f_inv = frames[hl.child].inverse();
  const robot::Vec3 knee = f_inv * frames[kn.child].translation();
  const robot::Vec3 wheel = f_inv * frames[wj.child].translation();
  const robot::Vec3 k_axis = f_inv.linear() * (frames[kn.child].linear() * kn.axis);
  axis_ = hl.axis.normalized();
  const double align = axis_.dot(k_axis.normalized());
  if (std::fabs(std::fabs(align) - 1.0) > 1e-9)
    throw Error(where + ": leg " + name + ": the HL and K axes are not parallel (planar leg IK needs them so)");
  sigma_ = align > 0 ? 1.0 : -1.0;
  robot::Vec3 x = robot::Vec3::UnitX() - axis_.dot(robot::Vec3::UnitX()) * axis_;
  if (x.norm() < 1e-9) throw Error(where + ": leg " + name + ": the HL axis points along the body's x axis");
  e1_ = x.normalized();
  e2_ = axis_.cross(e1_);
  thigh_ = knee;
  shank_ = wheel - knee;
  axial_ = wheel.dot(axis_);
  const double tu = thigh_.dot(e1_), tv = thigh_.dot(e2_);
  const double su = shank_.dot(e1_), sv = shank_.dot(e2_);
  l1_ = std::hypot(tu, tv);
  l2_ = std::hypot(su, sv);
  if (l1_ < 1e-6 || l2_ < 1e-6) throw Error(where + ": leg " + name + ": zero-length thigh or shank in the leg plane");
  thigh_angle_ = std::atan2(tv, tu);
  shank_angle_ = std::atan2(sv, su);
  // The knee angle between thigh and shank at the default pose fixes which of the two IK branches we keep.
  const double gamma0 = std::remainder(sigma_ * q0_k_ + shank_angle_ - thigh_angle_, 2 * kPi);
  bend_sign_ = gamma0 >= 0 ? 1.0 : -1.0;
}

robot::Transform LegKinematics::leg_frame(double q_hu) const {
  robot::Transform motion = robot::Transform::Identity();
  motion.linear() = Eigen::AngleAxisd(q_hu, hu_axis_).toRotationMatrix();
  return hip_origin_ * motion * hl_origin_;
}

robot::Vec3 LegKinematics::foot(double q_hl, double q_k) const {
  double su = shank_.dot(e1_), sv = shank_.dot(e2_);
  rotate(sigma_ * q_k, su, sv);
  double u = thigh_.dot(e1_) + su, v = thigh_.dot(e2_) + sv;
  rotate(q_hl, u, v);
  return u * e1_ + v * e2_ + axial_ * axis_;
}

bool LegKinematics::solve(double x, double z, double& q_hl, double& q_k) const {
  const robot::Vec3 p(x, 0.0, z);
  const double pu = p.dot(e1_), pv = p.dot(e2_);
  const double r2 = pu * pu + pv * pv;
  double c = (r2 - l1_ * l1_ - l2_ * l2_) / (2 * l1_ * l2_);
  const bool reachable = c >= -1.0 && c <= 1.0;
  c = std::clamp(c, -1.0, 1.0);
  const double gamma = bend_sign_ * std::acos(c);
  q_k = nearest_turn(sigma_ * (gamma - shank_angle_ + thigh_angle_), q0_k_);
  // Where the wheel is with that knee at q_HL = 0, then the thigh rotation that turns it onto the target.
  const double su = l2_ * std::cos(thigh_angle_ + gamma), sv = l2_ * std::sin(thigh_angle_ + gamma);
  const double vu = l1_ * std::cos(thigh_angle_) + su, vv = l1_ * std::sin(thigh_angle_) + sv;
  q_hl = nearest_turn(std::atan2(pv, pu) - std::atan2(vv, vu), q0_hl_);
  return reachable;
}

}  // namespace wh::control
