// wheely-sim's job: one robot on one terrain tile, held, driven, replayed or piped, written as a wheely.trajectory.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "io/output_options.hpp"
#include "io/record.hpp"
#include "sim/config.hpp"

namespace wh::app {

// The largest mass that may be added to the base (kg) and the longest simulation (s): bounds that keep ODE's
// numbers finite and a run finite.
inline constexpr double kMaxAddedMass = 100;
inline constexpr double kMaxDuration = 86400;
// How far from the origin a spawn on the plane may be (m): 1,000 km, farther than a robot drives in a day and well
// inside ODE's range (a spawn at 1e308 m aborted it); on a terrain the spawn must be on its tile instead.
inline constexpr double kMaxPlaneSpawn = 1e6;
// The fastest wheel speed drive mode may ask for (rad/s): Wheely's wheels are rated for 70.
inline constexpr double kMaxWheelSpeed = 1000;

struct SimOptions {
  std::string robot;              // URDF file
  std::vector<std::string> package_paths;  // where its package:// meshes are looked for (then ROS_PACKAGE_PATH)
  std::string terrain;            // wheely.terrain stream; empty: a flat plane at z = 0
  int tile = 0;                   // tile index (grid) or course index
  std::string spawn = "centre";   // "centre", "random" (seeded), or "X,Y"
  double heading = NAN;           // rad; NaN: the spawn strip's heading (0 on the plane)
  uint64_t seed = 1;
  double duration = -1;           // s; < 0: 10 s for hold and drive, until the input ends for replay and pipe
  std::string mode = "hold";      // hold, drive, replay, pipe
  double wheel_speed = 10;        // drive: wheel speed target, rad/s (positive rolls forward)
  std::string actions;            // replay: the action stream ("-" for stdin)
  double added_mass = 0;          // kg at the base's centre of mass
  sim::SimConfig sim;
  io::OutputOptions out;
};

// Run the simulation and write its stream; `producer` ("wheely-sim 0.1.0") and `args` go into the header.
// Throws UsageError / Error.
int run_sim(const SimOptions& options, const std::string& producer, const io::Map& args);

}  // namespace wh::app
