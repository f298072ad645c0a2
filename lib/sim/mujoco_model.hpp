// Wheely and a Ground as a MuJoCo model: the same bodies, inertias, joints, collision shapes and terrain geometry
// as the ODE World builds, written as MJCF and compiled. Built only where CMake found MuJoCo (WHEELY_MUJOCO).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "robot/model.hpp"
#include "sim/config.hpp"
#include "sim/ground.hpp"
#include "sim/mujoco_settings.hpp"
#include "sim/simulator.hpp"

namespace wh::sim {

// MuJoCo's version string (mj_versionString).
std::string mujoco_version();

// A compiled model and where the robot sits in it.
struct MujocoModel {
  std::shared_ptr<mjModel> model;  // heightfield samples filled in
  std::vector<int> body_of;        // model body -> MuJoCo body id (-1 for a fixed 'world' root)
  std::vector<int> robot_of_body;  // MuJoCo body id -> model body (-1 for the world body)
  std::vector<int> dof_of_joint;   // model joint -> its dof address
  std::vector<int> qpos_of_joint;  // model joint -> its qpos address
  std::vector<int> wheel_geoms;    // geoms of bodies that a continuous joint spins
  int free_qpos = -1, free_dof = -1;  // the root's free joint (-1 for a fixed base)
};

// The MJCF text: robot (bodies in the model's order, inertials as given, the base free unless fixed), terrain
// (boxes, heightfields with their elevation range, the safety plane), dt, gravity, solver and contact settings.
std::string mujoco_xml(const robot::Model& robot, const Ground& ground, const SimConfig& config,
                       const MujocoSettings& settings);
// Compiles it and fills the heightfields; Error with MuJoCo's message (unsupported shapes: meshes).
MujocoModel compile_mujoco(const robot::Model& robot, const Ground& ground, const SimConfig& config,
                           const MujocoSettings& settings);

}  // namespace wh::sim
