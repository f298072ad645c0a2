// moe-run: the mixture of experts (a selector and one expert policy per terrain kind, or a soft gate over experts)
// on rollout's runner.
#include "app/cli.hpp"
#include "app/episode_options.hpp"
#include "core/error.hpp"
#include "eval/controller_io.hpp"
#include "eval/rollout.hpp"
#include "export/export.hpp"
#include "moe/ensemble.hpp"
#include "moe/gate.hpp"
#include "moe/mixture.hpp"
#include "terrain/terrain.hpp"

int main(int argc, char** argv) {
  const std::string program = "moe-run";
  CLI::App app{"Run the mixture of experts on a terrain stream (grids or terrain-gen --course): each selection step "
               "the selector names the terrain kind from the last window of blind observations and that kind's "
               "expert acts. Writes rollout's wheely.rollout stream, with the acting expert, the selector's "
               "probabilities and the true kind in every step record."};
  wh::app::setup_app(app, program, true);

  std::string selector_path;
  std::vector<std::string> expert_specs;
  wh::moe::MixtureOptions mo;
  wh::app::EpisodeFlags ep;
  app.add_option("--selector", selector_path, "A wheely.selector file (selector-fit)");
  app.add_option("--expert", expert_specs, "An expert per class: KIND=POLICY, e.g. stairs-up=stairs-up.policy (repeat; "
                                           "in a --config TOML: expert = [\"flat=flat.policy\", ...])")
      ->allow_extra_args(false);
  app.add_option("--default-expert", mo.default_expert, "The kind whose expert acts until a whole window exists")
      ->capture_default_str();
  app.add_option("--select-every", mo.select_every, "Seconds between selections")->capture_default_str();
  app.add_option("--min-dwell", mo.min_dwell, "Seconds an expert acts at least before another may take over")
      ->capture_default_str();
  app.add_option("--margin", mo.margin, "A new kind must lead the acting one's probability by this much")
      ->capture_default_str();
  app.add_option("--confidence", mo.confidence,
                 "Below this top probability the default expert acts instead of the most probable kind's (0: never)")
      ->capture_default_str();
  app.add_option("--blend", mo.blend,
                 "Seconds over which a switch hands the action linearly from the old expert to the new (0: at once)")
      ->capture_default_str();
  app.add_option("--smooth", mo.smooth,
                 "Seconds: the hand-over reads an exponential running average of the selector's probabilities with "
                 "this time constant instead of each answer alone (0: each answer)")
      ->capture_default_str();
  app.add_flag("--oracle", mo.oracle, "Switch on the true kind under the robot instead of the selector (no --selector)");
  std::string gate_path;
  wh::moe::GateOptions go;
  CLI::Option* o_gate = app.add_option("--gate", gate_path,
      "A wheely.gate file (ppo-train --gate-expert) instead of a selector and experts: its network weighs the experts "
      "it holds every control step and the action is their weighted mix (step records carry gate_weights)");
  CLI::Option* o_topk = app.add_option("--top-k", go.top_k, "With --gate: only the k heaviest experts act, renormalised (0: all)")
      ->capture_default_str();
  o_topk->needs(o_gate);
  std::vector<std::string> ensemble_paths;
  app.add_option("--ensemble", ensemble_paths,
                 "A member of an ensemble (repeat, two or more): a wheely.gate or wheely.policy file; every member acts "
                 "on each observation and the action is the mean of theirs")
      ->allow_extra_args(false)
      ->excludes(o_gate);
  std::string export_path;
  app.add_option("--export", export_path, "Write the --gate, or the --selector alone, for a robot instead of running "
                                          "episodes: FILE.onnx (an ONNX model) or FILE.c (one C99 file)");
  wh::app::add_episode_options(app, ep);
  std::string obs_in;
  wh::app::add_obs_in_option(app, obs_in);

  return wh::app::run_main(app, program, argc, argv, [&] {
    wh::app::finish_episode_options(app, ep);
    if (!export_path.empty()) {
      if (app.count("--output") || app.count("--json"))
        throw wh::UsageError("--export writes FILE and no stream: drop -o and --json");
      if (go.top_k != 0) throw wh::UsageError("--export: a gate's top-k is not exportable (drop --top-k)");
      if (mo.oracle || !expert_specs.empty())
        throw wh::UsageError("--export writes the --gate, or the --selector alone: the mixture's switching between "
                             "experts is not exportable (drop --expert and --oracle)");
      if (gate_path.empty() == selector_path.empty())
        throw wh::UsageError("--export: expected --gate FILE or --selector FILE");
      const wh::exporter::Model model = gate_path.empty()
                                            ? wh::exporter::from_selector(*wh::selector::read_selector(selector_path))
                                            : wh::exporter::from_gate(*wh::control::read_gate(gate_path));
      wh::exporter::write_model(model, export_path, wh::app::producer(program));
      return 0;
    }
    std::unique_ptr<wh::control::Controller> controller;
    // A gate or an ensemble takes none of the selector's mixture's options.
    const auto refuse_mixture_options = [&app](const char* instead) {
      for (const char* other : {"--selector", "--expert", "--oracle", "--default-expert", "--select-every", "--min-dwell",
                                "--margin", "--confidence", "--blend", "--smooth"})
        if (app.count(other))
          throw wh::UsageError(std::string(other) + " applies to the selector's mixture, not " + instead);
    };
    if (!ensemble_paths.empty()) {
      refuse_mixture_options("--ensemble");
      std::vector<std::unique_ptr<wh::control::Controller>> members;
      for (const std::string& path : ensemble_paths) members.push_back(wh::moe::read_ensemble_member(path));
      controller = std::make_unique<wh::moe::EnsembleController>(std::move(members));
    } else if (!gate_path.empty()) {
      refuse_mixture_options("--gate");
      controller = std::make_unique<wh::moe::GateController>(wh::control::read_gate(gate_path), go);
    } else {
      if (mo.oracle && !obs_in.empty())
        throw wh::UsageError("--oracle switches on the true kind under the robot, which --obs-in's records lack");
      if (mo.oracle && !selector_path.empty()) throw wh::UsageError("--oracle switches on the true kind: drop --selector");
      if (!mo.oracle && selector_path.empty()) throw wh::UsageError("expected --selector FILE, --oracle, --gate FILE or --ensemble FILE ...");
      if (expert_specs.empty()) throw wh::UsageError("expected at least one --expert KIND=POLICY");
      std::vector<wh::moe::Expert> experts;
      for (const std::string& spec : expert_specs) {
        auto [kind, path] = wh::moe::parse_expert_spec(spec);
        experts.push_back({kind, wh::control::read_policy(path)});
      }
      std::shared_ptr<const wh::selector::Selector> selector;
      if (!selector_path.empty()) selector = wh::selector::read_selector(selector_path);
      controller = std::make_unique<wh::moe::MixtureController>(selector, std::move(experts), mo);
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
