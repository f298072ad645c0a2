// rollout: run a trained policy or a built-in controller on a terrain stream and write a wheely.rollout stream.
#include <CLI/CLI.hpp>

#include "app/cli.hpp"
#include "app/episode_options.hpp"
#include "control/bezier_gait.hpp"
#include "control/policy.hpp"
#include "core/error.hpp"
#include "eval/controller_io.hpp"
#include "eval/rollout.hpp"
#include "export/export.hpp"
#include "robot/model.hpp"
#include "task/robot_file.hpp"
#include "terrain/terrain.hpp"

int main(int argc, char** argv) {
  const std::string program = "rollout";
  CLI::App app{"Evaluate a policy or a built-in controller on a terrain stream: seeded episodes of the goal task on "
               "every selected tile, in parallel, written in episode order as a wheely.rollout stream."};
  wh::app::setup_app(app, program, true);

  std::string policy_path, controller_name;
  std::string robot_path = wh::app::share_path("robots/wheely.toml");
  std::vector<std::string> package_paths;
  wh::app::EpisodeFlags ep;
  wh::control::GaitConfig gait;

  CLI::Option* o_policy = app.add_option("--policy", policy_path, "A wheely.policy file (ppo-train): run its mean action");
  CLI::Option* o_ctrl = app.add_option("--controller", controller_name, "A built-in controller instead: bezier");
  o_policy->excludes(o_ctrl);
  std::string export_path;
  app.add_option("--export", export_path, "Write the --policy for a robot instead of running episodes: FILE.onnx (an "
                                          "ONNX model) or FILE.c (one C99 file)");
  wh::app::add_episode_options(app, ep);
  std::string obs_in;
  wh::app::add_obs_in_option(app, obs_in);
  app.add_option("--robot", robot_path, "Robot file (or bare URDF) for a built-in controller")->capture_default_str();
  app.add_option("--package-path", package_paths,
                 "Where the --robot URDF's package://NAME/ meshes are: DIR/NAME, DIR/share/NAME or DIR itself named "
                 "NAME; repeat for several, searched before ROS_PACKAGE_PATH");
  const std::string g = "Bezier gait";
  // The ranges GaitConfig::validate enforces, stated in --help and checked as the flags are read.
  auto G = [&](const char* flag, double& v, double lo, double hi, const char* help) {
    app.add_option(flag, v, help)->check(CLI::Range(lo, hi))->group(g)->capture_default_str();
  };
  G("--step-length", gait.step_length, -0.2, 0.2, "Wheel travel per stance, m");
  G("--step-height", gait.step_height, 0, 0.15, "Swing apex above the stance line, m");
  G("--overshoot", gait.overshoot, 0, 0.1, "Swing draws back, and reaches past, by this much, m");
  G("--gait-period", gait.period, 0.1, 20, "One gait cycle, s");
  G("--duty", gait.duty, 0, 1, "Stance fraction of the cycle (0 and 1 excluded)");
  G("--stance-height", gait.stance_height, -1, 0.3, "Wheel centre below the hip joint, m (< 0: the default pose's)");
  G("--steer-gain", gait.steer_gain, 0, 100, "Step-length difference per rad of heading error");

  return wh::app::run_main(app, program, argc, argv, [&] {
    if (policy_path.empty() && controller_name.empty())
      throw wh::UsageError("expected --policy FILE or --controller bezier (see rollout --help)");
    wh::app::finish_episode_options(app, ep);
    if (!export_path.empty()) {
      if (policy_path.empty())
        throw wh::UsageError("--export: the built-in controllers are not exportable (expected --policy FILE)");
      if (app.count("--output") || app.count("--json"))
        throw wh::UsageError("--export writes FILE and no stream: drop -o and --json");
      wh::exporter::write_model(wh::exporter::from_policy(*wh::control::read_policy(policy_path)), export_path,
                                wh::app::producer(program));
      return 0;
    }
    std::unique_ptr<wh::control::Controller> controller;
    if (!policy_path.empty()) {
      for (const char* gait_flag : {"--step-length", "--step-height", "--gait-period", "--overshoot", "--duty", "--stance-height",
                                    "--steer-gain", "--robot", "--package-path"})
        if (app.count(gait_flag)) throw wh::UsageError(std::string(gait_flag) + " applies to --controller bezier, not --policy");
      controller = std::make_unique<wh::control::PolicyController>(wh::control::read_policy(policy_path));
    } else {
      if (controller_name != "bezier")  // before loading the robot, so a typo is a usage error
        throw wh::UsageError("--controller: unknown controller '" + controller_name + "': expected bezier");
      wh::robot::LoadOptions load;
      load.package_paths = package_paths;
      auto model = std::make_shared<const wh::robot::Model>(wh::task::load_robot(robot_path, load));
      controller = wh::control::make_builtin(controller_name, model, gait);
    }
    if (!obs_in.empty()) {
      wh::app::refuse_episode_options(app, "--obs-in");
      wh::eval::run_controller_io(*controller, obs_in, ep.output, wh::app::args_map(app), wh::app::producer(program));
      return 0;
    }
    wh::terrain::TerrainSet set = wh::terrain::read_terrain(ep.terrain);
    wh::io::Writer writer(ep.output.output, {ep.output.json});
    wh::eval::run_rollout(set, *controller, ep.options, writer, wh::app::args_map(app), wh::app::producer(program));
    writer.commit();
    return 0;
  });
}
