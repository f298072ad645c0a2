// Robot files: the TOML file beside a URDF that says how the task drives that robot (which joints fill the
// action's slots, its default pose, gains, action scales, spawn height, fall contacts, observation scales and
// limits), read and checked here, and applied to the model and to the settings a command line leaves unset.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "robot/model.hpp"
#include "robot/urdf.hpp"
#include "sim/config.hpp"
#include "task/config.hpp"

namespace wh::task {

struct RobotFile {
  std::string path;       // as given (messages name it so)
  std::string urdf_path;  // its `urdf`, resolved against the robot file's directory
  robot::RobotSpec spec;  // joints, default pose, fall bodies and the file's text
  // Settings it gives, by their flag names (leg-kp, spawn-height, obs-scale-dof-vel, ...), in the file's order.
  std::vector<std::pair<std::string, double>> settings;
  // Limits that replace the URDF's: joint name -> N m (or N) and rad/s (or m/s).
  std::vector<std::pair<std::string, double>> effort, velocity;
};

// Parses a robot file's text; `name` stands for the file in messages, `dir` is where its `urdf` path starts.
// Throws Error naming the file, the line, the key and what was expected.
RobotFile parse_robot_file(const std::string& text, const std::string& name, const std::string& dir);
RobotFile read_robot_file(const std::string& path);

// The model a robot file describes, from its URDF's model: the limits it gives applied, its joints and bodies
// checked against the model (legs position-controlled, wheels continuous), and its spec attached.
robot::Model robot_model(const RobotFile& file, robot::Model urdf);
// What --robot names: a robot file (its URDF loaded through it), or a bare URDF (path ending in .urdf), which
// keeps the conventions of files made before robot files (Wheely's joint names, else every joint in model order).
robot::Model load_robot(const std::string& path, const robot::LoadOptions& options = {});

// Which bodies touching the ground end an episode as a fall, and which pay the collision term (all others but the
// wheels), by body index: a robot file's `contacts.fall`; for a bare URDF the base and bodies named *upper_leg
// (Wheely's), the wheels being bodies named *wheel.
struct ContactRoles {
  std::vector<int> fall, penalised;
  bool operator==(const ContactRoles&) const = default;
};
ContactRoles contact_roles(const robot::Model& model);
// Whether the task drives two models of one URDF alike: the same joints in the action's slots, at the same default
// pose, and the same contact roles. So a policy made before robot files (a bare URDF) and one trained through a
// robot file that restates its conventions (robots/wheely.toml) are one robot's.
bool same_drive(const robot::Model& a, const robot::Model& b);

// Sets every setting the model's robot file gives, except those `given` says the command line or its --config gave
// (they win; none without it: a built-in controller takes the robot file's values). Returns those it changed, with
// their new values (app::apply_robot_settings makes them the flags' defaults, so headers record them so).
using SettingGiven = std::function<bool(const std::string& setting)>;
std::vector<std::pair<std::string, double>> apply_robot_settings(const robot::Model& model, sim::SimConfig& sim,
                                                                 TaskConfig* task, const SettingGiven& given = {});
// The same for what --robot names, before its URDF is loaded (nothing for a bare URDF).
std::vector<std::pair<std::string, double>> apply_robot_settings(const std::string& robot_path, sim::SimConfig& sim,
                                                                 TaskConfig* task, const SettingGiven& given = {});

}  // namespace wh::task
