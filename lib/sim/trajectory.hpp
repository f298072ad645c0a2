// wheely.trajectory records: what the simulator knows each control step. The action input that drives it
// (wheely.actions or wheely.trajectory, msgpack or JSON Lines) is io::ActionInput, named here too.
#pragma once
#include "io/action_input.hpp"
#include "io/formats.hpp"
#include "io/json.hpp"
#include "io/record.hpp"
#include "sim/world.hpp"

namespace wh::sim {

using io::kTrajectoryFormat;
inline constexpr int kTrajectoryMajor = 1;
inline constexpr int kTrajectoryMinor = 1;  // 1.1: the end record
// The action input is lib/io's (it reads streams and knows nothing of the simulator); its names are here too.
using io::ActionInput;
using io::json_to_msgpack;
using io::kActionsFormat;
using io::kActionsMajor;

// Per-step labels that are not physics: where the robot is.
struct StepLabels {
  int episode = 0;
  const char* terrain = "flat";  // type of the piece under the base
  int level = 1;
  int tile = 0;
};

// Header fields of a trajectory stream describing the robot and the simulator settings.
io::Map trajectory_header(const World& world);
// One step record. `action` (action_size values) is the action applied in the step that led here, or nullptr.
io::Map state_record(const World& world, const StepLabels& labels, const double* action);

}  // namespace wh::sim
