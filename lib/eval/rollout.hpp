// Evaluation rollouts: a controller on every selected tile (or the course) of a terrain stream, N seeded episodes
// each, episodes in parallel (OpenMP, static schedule), written as a wheely.rollout stream in episode order, so the
// bytes depend on the seed and settings only, never on the thread count. An episode is the task's own episode
// (task::GoalEnv), so the controller sees exactly the observations a policy was trained on.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "control/controller.hpp"
#include "io/formats.hpp"
#include "io/record.hpp"
#include "io/stream.hpp"
#include "terrain/terrain.hpp"

namespace wh::eval {

using io::kRolloutFormat;
inline constexpr int kRolloutMajor = 1;
inline constexpr int kRolloutMinor = 3;  // 1.3: the end record

struct RolloutOptions {
  int episodes_per_tile = 1;
  std::vector<int> levels;  // only tiles of these levels (grid); empty: all
  std::vector<int> tiles;   // only these tile indices (grid); empty: all
  uint64_t seed = 1;
  int threads = 0;          // 0: every core OpenMP offers
  bool summary_only = false;
  double history = 5;        // s: length of each history window
  double history_every = 0;  // s: a history window this often (0: none)
  double episode_length = 0; // s: overrides the controller's task setting when > 0
  bool domain_randomization = false;  // keep the task's friction, mass, noise and push randomisation
  // Ranges that replace the task's and switch that randomisation on (empty: the task's, if kept): every policy
  // evaluated under one stated randomisation, whatever it was trained with.
  std::optional<std::array<double, 2>> friction_range;    // ground friction, [lo, hi]
  std::optional<std::array<double, 2>> added_mass_range;  // kg added to the base, [lo, hi]
  // Task settings given as flags (observation noise, pushes, the hardware's errors: app::add_perturbation_options):
  // the named ones of `perturbations` replace the controller's, whatever it was trained with.
  task::TaskConfig perturbations;
  std::vector<std::string> perturbations_given;
  int shard = 0, shards = 1;  // run only the episodes e with e % shards == shard (their numbers and seeds kept)
  double physics_dt = 0;      // s: physics step to evaluate at, the control period kept (0: the controller's own)
};

// One planned episode: its number in the stream, the piece it runs on and the seed of its spawn (and
// randomisation).
struct EpisodePlan {
  long long episode = 0;
  int tile = 0;  // index of the piece whose goal and spawn strip it uses (0 for a course: the spawn segment)
  uint64_t seed = 0;
};

// `sim` stepped at physics_dt with the decimation that keeps its control period (unchanged for 0); UsageError
// unless physics_dt divides the control period exactly.
sim::SimConfig with_physics_dt(sim::SimConfig sim, double physics_dt);
// A comma-separated list of integers and ranges ("6,8,10", "1-5,9") for setting `key`; BadValue otherwise.
std::vector<int> parse_int_list(const std::string& text, const std::string& key);
// The episodes in stream order: the selected tiles in index order, episodes_per_tile each (one course counts as
// one tile); with shards > 1, only every shards-th of them from shard on, each keeping its number and seed. Throws UsageError when the selection is empty or names a tile or level the terrain lacks.
std::vector<EpisodePlan> plan_episodes(const terrain::TerrainSet& set, const RolloutOptions& o);
// The seed of episode e of a run seeded `seed` (independent of every other episode).
uint64_t episode_seed(uint64_t seed, long long episode);
// The piece under a point: one rule for rollouts and trajectories, in lib/terrain.
using terrain::piece_under;

// The sim and task settings a rollout runs with: the controller's, with the episode length, randomisation and
// perturbation options applied.
task::TaskConfig rollout_task_config(const control::Controller& c, const RolloutOptions& o);

// The program's arguments for the stream header without --threads, which never changes the output, so that the
// whole stream (header included) is the same bytes for any thread count, and without --obs-in, which names where a
// controller run outside the simulator reads its observations (a live stream, as -o names where outputs go).
io::Map header_args(const io::Map& args);

// Runs every planned episode and writes the header and records to `out` (the caller commits).
// `args` and `producer` go into the header. Returns the number of episodes.
long long run_rollout(const terrain::TerrainSet& set, const control::Controller& controller, const RolloutOptions& o,
                      io::Writer& out, const io::Map& args, const std::string& producer);

}  // namespace wh::eval
