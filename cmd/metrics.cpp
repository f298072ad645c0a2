// metrics: success rates, torque, speed, energy, paths, learning curves, where episodes failed on courses and 3-D
// replays from rollout, moe-run, wheely-sim and ppo-train streams.
#include <cstdio>
#include <limits>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "metrics/report.hpp"
#include "viz/replay_page.hpp"

int main(int argc, char** argv) {
  const std::string name = "metrics";
  constexpr long long kLastEpisode = std::numeric_limits<long long>::max();
  CLI::App app{"Report evaluation figures (the paper's Figs. 6-8), learning curves and 3-D replays from Wheely streams"};
  wh::app::setup_app(app, name, false);
  app.require_subcommand(1);
  wh::metrics::ReportOptions o;

  auto common = [&](CLI::App* sub) {
    sub->add_option("inputs", o.inputs, "Input streams (files, or - for stdin)")->capture_default_str();
    sub->add_option("-l,--label", o.labels, "A name per input for the controller column (default: the header's controller)")
        ->allow_extra_args(false);  // one name per -l, so the inputs that follow stay inputs
    sub->add_option("-f,--format", o.format, "Output: table, csv, md or json")->capture_default_str();
    sub->add_option("--plot", o.plot, "Also draw the figure with gnuplot: FILE.png or FILE.svg");
  };
  CLI::App* success = app.add_subcommand("success", "Success rate with counts and 95 % intervals by group (Fig. 6)");
  common(success);
  success->add_option("--by", o.by, "Group by any of controller,terrain,direction,level")->capture_default_str();
  CLI::App* episodes = app.add_subcommand("episodes", "Per-group means of speed, peak speed, torque, energy (Figs. 7, 8)");
  common(episodes);
  episodes->add_option("--by", o.by, "Group by any of controller,terrain,direction,level")->capture_default_str();
  episodes->add_option("--plot-y", o.plot_y, "Column to plot against level (default mean_speed)");
  CLI::App* series = app.add_subcommand("series", "A per-step quantity over one episode (torque, speed, power, height)");
  common(series);
  series->add_option("-q,--quantity", o.quantity, "torque, speed, power or height")->capture_default_str();
  series->add_option("-e,--episode", o.episode, "Episode number (default: the first in each input)")
      ->check(wh::app::whole_range(0, kLastEpisode));
  CLI::App* path = app.add_subcommand("path", "The base's path seen from the side, over the terrain profile");
  common(path);
  path->add_option("-e,--episode", o.episode, "Episode number (default: the first in each input)")
      ->check(wh::app::whole_range(0, kLastEpisode));
  path->add_option("-t,--terrain", o.terrain, "Terrain stream, for the ground profile under the path");
  CLI::App* curve = app.add_subcommand("curve", "Learning curves from ppo-train logs");
  common(curve);
  // One argument a --fields, split at its commas: the log's name after it stays an input.
  curve->add_option("--fields", o.fields, "Training-log fields to report")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->capture_default_str();

  CLI::App* selection = app.add_subcommand("selection", "A mixture's selection accuracy, switches and delay after a "
                                                        "terrain change (moe-run step records)");
  common(selection);
  selection->add_option("--bin", o.bin, "Accuracy over episode time in bins of this many seconds instead")
      ->check(wh::app::finite_range(0.01, wh::kMaxEpisodeSeconds));
  selection->add_option("-e,--episode", o.episode, "Episode whose expert and true kind --plot draws (default: the first)")
      ->check(wh::app::whole_range(0, kLastEpisode));
  CLI::App* gate = app.add_subcommand("gate", "A soft gate's weights and their entropy by the true kind under the "
                                              "robot (moe-run --gate step records)");
  common(gate);
  CLI::App* summary = app.add_subcommand("summary", "One row per controller: success with its 95 % interval, selection "
                                                    "accuracy and delay (moe-run step records), speed, torque, energy");
  common(summary);
  CLI::App* failures = app.add_subcommand("failures", "Where the failed episodes ended on courses: at a junction (by "
                                                      "the pair of kinds), on a kind or a strip");
  common(failures);
  failures->add_option("-t,--terrain", o.terrain, "The course or grid of courses the episodes ran on")->required();
  failures->add_option("--radius", o.radius, "An end this near a junction, either side, is at it (m)")
      ->check(wh::app::finite_range(0, wh::metrics::kMaxJunctionRadius))
      ->capture_default_str();

  CLI::App* replay = app.add_subcommand("replay", "One episode as a self-contained 3-D HTML page (rollout, moe-run or "
                                                  "wheely-sim step records)");
  wh::viz::ReplayOptions ro;
  ro.robot = wh::app::share_path("robots/wheely.toml");
  replay->add_option("input", ro.input, "A wheely.rollout or wheely.trajectory stream (or - for stdin)")->capture_default_str();
  replay->add_option("-o,--output", ro.output, "The HTML page (- for stdout)")->capture_default_str();
  replay->add_option("-e,--episode", ro.episode, "Episode number (default: the first in the stream)")
      ->check(wh::app::whole_range(0, kLastEpisode));
  replay->add_option("--robot", ro.robot, "The robot file or URDF (its robot name must be the stream's)")->capture_default_str();
  replay->add_option("-t,--terrain", ro.terrain, "Terrain stream (default: the rollout header's description, or the "
                                                 "file wheely-sim names)");
  replay->add_option("--three-js", ro.three_js, "three.js to inline (Debian's libjs-three)")->capture_default_str();

  return wh::app::run_main(app, name, argc, argv, [&]() {
    if (replay->parsed()) {
      wh::viz::write_replay(ro);
      return 0;
    }
    std::string out;
    if (success->parsed()) out = wh::metrics::report_success(o);
    else if (episodes->parsed()) out = wh::metrics::report_episodes(o);
    else if (series->parsed()) out = wh::metrics::report_series(o);
    else if (path->parsed()) out = wh::metrics::report_path(o);
    else if (selection->parsed()) out = wh::metrics::report_selection(o);
    else if (summary->parsed()) out = wh::metrics::report_summary(o);
    else if (gate->parsed()) out = wh::metrics::report_gate(o);
    else if (failures->parsed()) out = wh::metrics::report_failures(o);
    else out = wh::metrics::report_curve(o);
    wh::io::write_file("-", out);
    return 0;
  });
}
