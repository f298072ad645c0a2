// The observation: its size and element names, and its layout (which blind values a controller sees, in which
// order, scaled and clipped how). Policies and selectors are only interchangeable when their layouts agree, so
// this is the one place that says what an observation is (scales and clip from the task settings).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "io/record.hpp"
#include "task/config.hpp"

namespace wh::task {

inline constexpr int kActionSize = 16;
inline constexpr int kLegJoints = 12;

// Where each part of the observation starts, in order; every reader and writer of an element indexes through these.
inline constexpr int kObsAngVel = 0;                              // 3: base angular velocity (gyro), x y z
inline constexpr int kObsGravity = kObsAngVel + 3;                // 3: gravity projected into the base frame
inline constexpr int kObsDofPos = kObsGravity + 3;                // kLegJoints: leg joint positions off default
inline constexpr int kObsDofVel = kObsDofPos + kLegJoints;        // kActionSize: every joint's velocity
inline constexpr int kObsLastAction = kObsDofVel + kActionSize;   // kActionSize: the action being applied
inline constexpr int kObsReached = kObsLastAction + kActionSize;  // 1: 1 inside the goal's radius, else 0
inline constexpr int kObsHeadingError = kObsReached + 1;          // 1: heading to the goal, wrapped
inline constexpr int kObsSize = kObsHeadingError + 1;             // 52

// Names of the observation elements in order (for stream headers and docs).
const std::array<const char*, kObsSize>& observation_names();

struct ObsLayout {
  std::vector<std::string> names;  // the kObsSize element names, in order
  double scale_ang_vel = 0, scale_gravity = 0, scale_dof_pos = 0, scale_dof_vel = 0, scale_heading = 0;
  double clip = 0;
  bool operator==(const ObsLayout&) const = default;
};

// The layout of this version's observations under task settings c.
ObsLayout observation_layout(const TaskConfig& c);
// {names, scales: {ang_vel, gravity, dof_pos, dof_vel, heading}, clip}.
io::Map to_map(const ObsLayout& l);
// Reads what to_map wrote; errors name the record and field.
ObsLayout obs_layout_from_fields(const io::Fields& f);
// What the robot senses in one control step, in the joint order of the actions.
struct Sensors {
  const double* imu_ang_vel = nullptr;        // 3: gyro, base frame, rad/s
  const double* projected_gravity = nullptr;  // 3: unit gravity direction, base frame
  const double* joint_pos = nullptr;          // kActionSize: rad (only the kLegJoints leg joints are read)
  const double* joint_vel = nullptr;          // kActionSize: rad/s
};

// The observation (kObsSize floats) a policy acts on, from the sensors, the robot's default leg pose (kLegJoints),
// the action being applied (kActionSize, already clipped), and the two commands: the planar distance to the goal
// (m; 'reached' within the position radius) and the heading error (rad). Each element scaled and clipped as c
// says; with `noise` (c.obs_noise), noise drawn from it in element order: uniform within the noise level x the
// group's noise, or Gaussian of that deviation with c.obs_noise_gaussian. The one place an observation is
// made: the task's environments and a controller fed from outside the simulator alike.
void write_observation(const TaskConfig& c, const Sensors& s, const double* default_pos, const double* action,
                       double goal_distance, double heading_error, Rng* noise, float* out);

// The first difference between two layouts in words ("element 3: gravity_x against ang_vel_x"); empty when equal.
std::string layout_difference(const ObsLayout& have, const ObsLayout& want);

}  // namespace wh::task
