// The action's joint order and default pose (a robot file's, or for a bare URDF Wheely's names and pose), and
// which way each wheel rolls forward: the one convention actions, observations and streams share.
#include "robot/wheely.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace wh::robot {

const std::array<const char*, kWheelyJointCount>& wheely_joint_names() {
  static const std::array<const char*, kWheelyJointCount> names = {
      "FL_HU", "FL_HL", "FL_K", "FR_HU", "FR_HL", "FR_K", "BL_HU", "BL_HL",
      "BL_K",  "BR_HU", "BR_HL", "BR_K", "FL_W",  "FR_W",  "BL_W",  "BR_W"};
  return names;
}

const std::array<double, kWheelyJointCount>& wheely_default_pose() {
  constexpr double d = M_PI / 180.0;
  static const std::array<double, kWheelyJointCount> pose = {
      -5 * d, 30 * d, -60 * d, 5 * d, -30 * d, 60 * d, -5 * d, 30 * d, -60 * d, 5 * d, -30 * d, 60 * d, 0, 0, 0, 0};
  return pose;
}

JointMap joint_map(const Model& model) {
  JointMap map;
  if (model.spec) {
    // A robot file's joints fill the slots; robot_model checked they exist, their types and the pose.
    map.wheely = model.spec->joints.size() == static_cast<size_t>(kWheelyJointCount) && model.spec->legs == 12;
    for (size_t k = 0; k < model.spec->joints.size(); ++k) {
      int i = 0;
      while (model.joints[i].name != model.spec->joints[k]) ++i;  // robot_model checked it is there
      const Joint& j = model.joints[i];
      map.names.push_back(j.name);
      map.model_joint.push_back(i);
      map.default_pos.push_back(model.spec->default_pos[k]);
      map.velocity_control.push_back(k >= model.spec->legs);
    }
    return map;
  }
  std::vector<int> found;
  for (const char* n : wheely_joint_names()) found.push_back(model.joint_index(n));
  map.wheely = std::none_of(found.begin(), found.end(), [](int i) { return i < 0; });
  if (map.wheely) {
    for (int k = 0; k < kWheelyJointCount; ++k) {
      const Joint& j = model.joints[found[k]];
      map.names.push_back(j.name);
      map.model_joint.push_back(found[k]);
      double q0 = wheely_default_pose()[k];
      if (j.limited) q0 = std::clamp(q0, j.lower, j.upper);
      map.default_pos.push_back(q0);
      map.velocity_control.push_back(j.type == JointType::Continuous);
    }
    return map;
  }
  for (size_t i = 0; i < model.joints.size(); ++i) {
    const Joint& j = model.joints[i];
    map.names.push_back(j.name);
    map.model_joint.push_back(static_cast<int>(i));
    map.default_pos.push_back(j.limited ? std::clamp(0.0, j.lower, j.upper) : 0.0);
    map.velocity_control.push_back(j.type == JointType::Continuous);
  }
  return map;
}

std::vector<double> forward_wheel_signs(const Model& model) {
  const JointMap map = joint_map(model);
  std::vector<double> q(model.joints.size(), 0.0);
  for (size_t k = 0; k < map.size(); ++k) q[map.model_joint[k]] = map.default_pos[k];
  std::vector<Transform> fk = model.forward_kinematics(q);
  std::vector<double> signs(map.size(), 0.0);
  for (size_t k = 0; k < map.size(); ++k) {
    if (!map.velocity_control[k]) continue;
    const Joint& j = model.joints[map.model_joint[k]];
    // A wheel spinning at w about axis a rolls its centre along w a x (its radius up), i.e. along a x z.
    const Vec3 a = fk[j.child].linear() * j.axis;
    const Vec3 d = a.cross(Vec3::UnitZ());
    if (std::abs(d.x()) < 0.5)
      throw UsageError(model.path + ": joint '" + j.name + "' does not roll along the base's x axis, so 'forward' "
                       "is not defined for it (drive mode needs wheels whose axes are across the base)");
    signs[k] = d.x() > 0 ? 1.0 : -1.0;
  }
  return signs;
}

}  // namespace wh::robot
