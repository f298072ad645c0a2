// rollout: run a trained policy or a built-in controller on a terrain stream and write a wheely.rollout stream.
#include <CLI/CLI.hpp>

#include "control/bezier_gait.hpp"
#include "control/policy.hpp"
#include "eval/rollout.hpp"
#include "io/cli.hpp"
#include "io/error.hpp"
#include "robot/model.hpp"
#include "terrain/terrain.hpp"

int main(int argc, char** argv) {
  const std::string program = "rollout";
  CLI::App app{"Evaluate a policy or a built-in controller on a terrain stream: seeded episodes of the goal task on "
               "every selected tile, in parallel, written in episode order as a wheely.rollout stream."};
  wh::io::setup_app(app, program, true);

  std::string policy_path, controller_name, terrain_path = "-", levels, tiles;
  std::string robot_path = wh::io::share_path("robots/wheely.urdf");
  wh::eval::RolloutOptions ro;
  wh::control::GaitConfig gait;
  wh::io::OutputOptions out;

  CLI::Option* o_policy = app.add_option("--policy", policy_path, "A wheely.policy file (ppo-train): run its mean action");
  CLI::Option* o_ctrl = app.add_option("--controller", controller_name, "A built-in controller instead: bezier");
  o_policy->excludes(o_ctrl);
  app.add_option("--terrain", terrain_path, "Terrain stream (terrain-gen), - for stdin")->capture_default_str();
  app.add_option("--episodes-per-tile", ro.episodes_per_tile, "Episodes on each selected tile (or the course)")
      ->capture_default_str();
  app.add_option("--levels", levels, "Only tiles of these levels: e.g. 6,8,10 or 1-5");
  app.add_option("--tiles", tiles, "Only these tile indices (row-major): e.g. 0,3 or 0-9");
  app.add_option("--seed", ro.seed, "Seed of the spawn points (and of any randomisation)")->capture_default_str();
  app.add_option("--threads", ro.threads, "Episodes run in parallel on this many threads (0: every core); the output "
                                          "does not depend on it")
      ->check(wh::io::thread_count())
      ->capture_default_str();
  app.add_flag("--summary-only", ro.summary_only, "Write only the episode records (and history windows), no steps");
  app.add_option("--history", ro.history, "Length of each history window, s")->capture_default_str();
  app.add_option("--history-every", ro.history_every, "Write a history window every this many seconds (0: none)")
      ->capture_default_str();
  app.add_option("--episode-length", ro.episode_length, "Episode time limit, s (default: the controller's task setting, 60)");
  app.add_flag("--domain-randomization", ro.domain_randomization,
               "Keep the task's friction, mass, observation-noise and push randomisation (off: as built, clean sensors)");
  app.add_option("--robot", robot_path, "Robot URDF for a built-in controller")->capture_default_str();
  const std::string g = "Bezier gait";
  app.add_option("--step-length", gait.step_length, "Wheel travel per stance, m")->group(g)->capture_default_str();
  app.add_option("--step-height", gait.step_height, "Swing apex above the stance line, m")->group(g)->capture_default_str();
  app.add_option("--overshoot", gait.overshoot, "Swing draws back, and reaches past, by this much, m")
      ->group(g)->capture_default_str();
  app.add_option("--gait-period", gait.period, "One gait cycle, s")->group(g)->capture_default_str();
  app.add_option("--duty", gait.duty, "Stance fraction of the cycle")->group(g)->capture_default_str();
  app.add_option("--stance-height", gait.stance_height, "Wheel centre below the hip joint, m (< 0: the default pose's)")
      ->group(g)->capture_default_str();
  app.add_option("--steer-gain", gait.steer_gain, "Step-length difference per rad of heading error")
      ->group(g)->capture_default_str();
  wh::io::add_output_options(app, out);

  return wh::io::run_main(app, program, argc, argv, [&] {
    if (policy_path.empty() && controller_name.empty())
      throw wh::UsageError("expected --policy FILE or --controller bezier (see rollout --help)");
    if (!levels.empty() || app.count("--levels")) ro.levels = wh::eval::parse_int_list(levels, "--levels");
    if (!tiles.empty() || app.count("--tiles")) ro.tiles = wh::eval::parse_int_list(tiles, "--tiles");
    for (int l : ro.levels)
      if (l < 1) throw wh::UsageError("--levels: levels start at 1");
    std::unique_ptr<wh::control::Controller> controller;
    if (!policy_path.empty()) {
      for (const char* gait_flag : {"--step-length", "--step-height", "--gait-period", "--overshoot", "--duty", "--stance-height",
                                    "--steer-gain", "--robot"})
        if (app.count(gait_flag)) throw wh::UsageError(std::string(gait_flag) + " applies to --controller bezier, not --policy");
      controller = std::make_unique<wh::control::PolicyController>(wh::control::read_policy(policy_path));
    } else {
      if (controller_name != "bezier")  // before loading the robot, so a typo is a usage error
        throw wh::UsageError("--controller: unknown controller '" + controller_name + "': expected bezier");
      auto model = std::make_shared<const wh::robot::Model>(wh::robot::load_urdf(robot_path));
      controller = wh::control::make_builtin(controller_name, model, gait);
    }
    wh::terrain::TerrainSet set = wh::terrain::read_terrain(terrain_path);
    wh::io::Writer writer(out.output, {out.json});
    wh::eval::run_rollout(set, *controller, ro, writer, wh::io::args_map(app), wh::io::producer(program));
    writer.commit();
    return 0;
  });
}
