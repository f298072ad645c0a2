// The action's joint slots: the one joint order used by actions, observations and streams, the default pose, and
// which way each wheel rolls the robot forward. A robot file (task/robot_file.hpp) names which of its joints fill
// the 16 slots; the slots, and so the observation and action names every policy records, are named after Wheely's
// joints, the robot they were first laid out for. A bare URDF without a robot file (policy files made before robot
// files) keeps Wheely's names and default pose.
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
  bool wheely = false;                  // the 16 slots are filled: by a robot file, or Wheely's joint names
                                        // (matched ignoring '_' and case) in a bare URDF
  std::vector<std::string> names;       // controlled joints as the model spells them, in action order
  std::vector<int> model_joint;         // index into Model::joints of each
  std::vector<double> default_pos;      // default position of each (the robot file's; a bare URDF: Wheely's pose,
                                        // else 0 clamped to the limits)
  std::vector<bool> velocity_control;   // continuous joints take velocity targets, the others position targets
  size_t size() const { return names.size(); }
};

// The robot file's joints when the model has one; else Wheely order when the model has every Wheely joint;
// otherwise every moving joint in model order.
JointMap joint_map(const Model& model);

// Per wheel (velocity-controlled joint, action order): +1 if a positive speed rolls the robot forward (+x of
// the base), -1 if backward; 0 for position-controlled joints. Throws UsageError when a wheel's axis does not
// tell (it lies along the base's x axis).
std::vector<double> forward_wheel_signs(const Model& model);

}  // namespace wh::robot
