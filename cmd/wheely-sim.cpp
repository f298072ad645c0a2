// wheely-sim: Wheely in ODE on one terrain tile: hold the default pose, drive, replay actions, or run in lockstep
// with a controller through a pipe; writes a wheely.trajectory stream.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>

#include "app/cli.hpp"
#include "app/setting_flags.hpp"
#include "app/wheely_sim.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  const std::string program = "wheely-sim";
  CLI::App app{"Simulate Wheely (ODE) on a terrain tile and write a wheely.trajectory stream: hold the default pose, "
               "drive at a wheel speed, replay an action stream, or step in lockstep with actions read from stdin."};
  wh::app::setup_app(app, program, true);
  wh::app::SimOptions o;
  o.robot = wh::app::share_path("robots/wheely.toml");
  bool no_self_collision = false;

  app.add_option("--mode", o.mode, "hold, drive, replay or pipe")->capture_default_str();
  app.add_option("--robot", o.robot, "Robot file (TOML naming its URDF; a bare .urdf takes Wheely's conventions)")
      ->capture_default_str();
  app.add_option("--package-path", o.package_paths,
                 "Where the URDF's package://NAME/ meshes are: DIR/NAME, DIR/share/NAME or DIR itself named NAME; "
                 "repeat for several, searched before ROS_PACKAGE_PATH");
  app.add_option("--terrain", o.terrain, "wheely.terrain stream from terrain-gen (default: a flat plane)");
  app.add_option("--tile", o.tile, "Tile index in the terrain (grid: row-major)")->capture_default_str();
  app.add_option("--spawn", o.spawn, "centre, random (seeded) or X,Y on the tile")->capture_default_str();
  std::string heading = "strip";
  app.add_option("--heading", heading, "Yaw at spawn, rad, or strip for the spawn strip's")->capture_default_str();
  app.add_option("--seed", o.seed, "Seed for the random spawn and the solver")->capture_default_str();
  app.add_option("--duration", o.duration,
                 "Seconds to simulate (default: 10 for hold and drive, until the input ends for replay and pipe)")
      ->check(CLI::Range(0.0, wh::app::kMaxDuration));
  app.add_option("--wheel-speed", o.wheel_speed, "drive: wheel speed target, rad/s (positive: forward)")
      ->check(wh::app::finite_range(-wh::app::kMaxWheelSpeed, wh::app::kMaxWheelSpeed))
      ->capture_default_str();
  app.add_option("--actions", o.actions, "replay: wheely.actions or wheely.trajectory stream (- for stdin)");
  // The simulation settings a single run is tuned by, from the table ppo-train and policy files use (the order
  // is the one stream headers record the arguments in).
  wh::app::add_sim_options(app, o.sim,
                           {"dt", "decimation", "friction", "solver", "quickstep-iterations", "leg-kp", "leg-kd",
                            "leg-action-scale", "wheel-kp", "wheel-kd", "wheel-action-scale", "spawn-height"});
  app.add_option("--added-mass", o.added_mass, "Mass added to the base, kg")
      ->check(CLI::Range(0.0, wh::app::kMaxAddedMass))
      ->capture_default_str();
  app.add_flag("--no-self-collision", no_self_collision, "Let non-adjacent links pass through each other");
  wh::app::add_output_options(app, o.out);

  return wh::app::run_main(app, program, argc, argv, [&]() {
    if (heading != "strip") {
      char* end = nullptr;
      o.heading = std::strtod(heading.c_str(), &end);
      // One turn either way: a yaw of 1e308 rad has no digits left for its angle.
      if (end == heading.c_str() || *end || !(std::fabs(o.heading) <= 2 * M_PI))
        throw wh::UsageError("--heading '" + heading + "': expected radians, -6.28319 to 6.28319, or strip");
    }
    o.sim.self_collision = !no_self_collision;
    // The robot file's gains, action scales and spawn height, where the command line gives none.
    wh::app::apply_robot_settings(o.robot, app, o.sim, nullptr);
    return wh::app::run_sim(o, wh::app::producer(program), wh::app::args_map(app));
  });
}
