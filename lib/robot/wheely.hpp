// Wheely's joint conventions: the one joint order used by actions, observations and streams, the default pose,
// and which way each wheel rolls the robot forward.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "robot/model.hpp"

namespace wh::robot {

inline constexpr int kWheelyJointCount = 16;

// Legs FL, FR, BL, BR, each HU, HL, K (12 position-controlled joints), then the wheels FL_W, FR_W, BL_W, BR_W.
const std::array<const char*, kWheelyJointCount>& wheely_joint_names();
// The authors' default pose in that order (rad): HU -+5, HL +-30, K -+60 deg (left/right); wheels 0.
const std::array<double, kWheelyJointCount>& wheely_default_pose();

// Which model joints the controller drives, in action order, and how.
struct JointMap {
  bool wheely = false;                  // the model has all 16 Wheely joints (matched ignoring '_' and case)
  std::vector<std::string> names;       // controlled joints as the model spells them, in action order
  std::vector<int> model_joint;         // index into Model::joints of each
  std::vector<double> default_pos;      // default position of each (Wheely pose, else 0 clamped to the limits)
  std::vector<bool> velocity_control;   // continuous joints take velocity targets, the others position targets
  size_t size() const { return names.size(); }
};

// Wheely order when the model has every Wheely joint; otherwise every moving joint in model order.
JointMap joint_map(const Model& model);

// Per wheel (velocity-controlled joint, action order): +1 if a positive speed rolls the robot forward (+x of
// the base), -1 if backward; 0 for position-controlled joints. Throws UsageError when a wheel's axis does not
// tell (it lies along the base's x axis).
std::vector<double> forward_wheel_signs(const Model& model);

}  // namespace wh::robot
