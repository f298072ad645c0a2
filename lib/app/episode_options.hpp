// The episode options every evaluation program takes (rollout, moe-run): terrain, tile and level selection,
// episodes, seed, threads, length, randomisation, history windows and the output, declared once; and --obs-in, which
// runs the controller outside the simulator instead (eval/controller_io).
#pragma once
#include <string>

#include <CLI/CLI.hpp>

#include "app/cli.hpp"
#include "eval/rollout.hpp"

namespace wh::app {

struct EpisodeFlags {
  std::string terrain = "-";
  std::string levels, tiles;  // as given; parsed into options by finish_episode_options
  std::string shard;          // "I/N", parsed by finish_episode_options
  std::string friction_range, added_mass_range;  // "LO,HI", parsed by finish_episode_options
  task::TaskConfig perturbations;  // the perturbation flags, copied into options by finish_episode_options
  eval::RolloutOptions options;
  io::OutputOptions output;
};

// Adds --terrain, --episodes-per-tile, --levels, --tiles, --seed, --threads, --summary-only, --history,
// --history-every, --episode-length, --domain-randomization, --friction-range, --added-mass-range, --shard, -o,
// --json and the task's perturbation settings (add_perturbation_options, app/setting_flags).
void add_episode_options(CLI::App& app, EpisodeFlags& f);
// After parsing: the level and tile lists, the shard, the randomisation ranges and the perturbations given into
// options (UsageError on a bad list, a level below 1, a bad shard or a range that is not LO,HI with LO <= HI in the
// flag's bounds).
void finish_episode_options(const CLI::App& app, EpisodeFlags& f);
// Adds --obs-in FILE (the controller runs outside the simulator) to rollout or moe-run.
CLI::Option* add_obs_in_option(CLI::App& app, std::string& path);
// Throws UsageError naming the first episode option or perturbation given (all but -o and --json): a run with
// `instead` (--obs-in) simulates no episodes.
void refuse_episode_options(const CLI::App& app, const std::string& instead);

}  // namespace wh::app
