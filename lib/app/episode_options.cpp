// The evaluation programs' episode flags declared once, checked, and turned into rollout options.
#include "app/episode_options.hpp"

#include <cmath>
#include <cstdio>

#include "app/cli.hpp"
#include "app/setting_flags.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"
#include "io/bad_value.hpp"

namespace wh::app {

void add_episode_options(CLI::App& app, EpisodeFlags& f) {
  eval::RolloutOptions& ro = f.options;
  app.add_option("--terrain", f.terrain, "Terrain stream (terrain-gen), - for stdin")->capture_default_str();
  app.add_option("--episodes-per-tile", ro.episodes_per_tile, "Episodes on each selected tile (or the course)")
      ->check(whole_range(1, kMaxEpisodesPerTile))->capture_default_str();
  app.add_option("--levels", f.levels, "Only tiles of these levels: e.g. 6,8,10 or 1-5");
  app.add_option("--tiles", f.tiles, "Only these tile indices (row-major): e.g. 0,3 or 0-9");
  app.add_option("--seed", ro.seed, "Seed of the spawn points (and of any randomisation)")->capture_default_str();
  app.add_option("--threads", ro.threads, "Episodes run in parallel on this many threads (0: every core); the output "
                                          "does not depend on it")
      ->check(thread_count())
      ->capture_default_str();
  app.add_flag("--summary-only", ro.summary_only, "Write only the episode records (and history windows), no steps");
  app.add_option("--history", ro.history, "Length of each history window, s")->capture_default_str();
  app.add_option("--history-every", ro.history_every, "Write a history window every this many seconds (0: none)")
      ->capture_default_str();
  app.add_option("--episode-length", ro.episode_length, "Episode time limit, s (default: the controller's task setting, 60)");
  app.add_flag("--domain-randomization", ro.domain_randomization,
               "Keep the task's friction, mass, observation-noise and push randomisation (off: as built, clean sensors)");
  app.add_option("--friction-range", f.friction_range,
                 "Randomise the ground friction per episode over LO,HI instead of the task's range (this randomisation "
                 "on even without --domain-randomization)");
  app.add_option("--added-mass-range", f.added_mass_range,
                 "Add a mass drawn from LO,HI kg to the base per episode instead of the task's range (this "
                 "randomisation on even without --domain-randomization)");
  app.add_option("--physics-dt", f.options.physics_dt,
                 "Evaluate at this physics step, s, keeping the controller's control period (the decimation follows; "
                 "0: the step it was trained at)")
      ->capture_default_str();
  app.add_option("--shard", f.shard,
                 "Run only every N-th episode from the I-th (I/N, 0 <= I < N), for several processes or machines; "
                 "metrics reads the N outputs as one");
  app.add_option("--engine", f.engine,
                 "Physics engine of the episodes: ode (the default, as trained) or mujoco (where the build has it)")
      ->capture_default_str();
  app.add_option("--mujoco", f.mujoco,
                 "With --engine mujoco: MuJoCo's own settings as KEY=VALUE,... (solref-time, solref-damping, "
                 "solimp-min, solimp-max, solimp-width, condim, torsional-friction, rolling-friction, wheel-friction, "
                 "elliptic, pd-damper, armature, damping, limit-solref-time, iterations, noslip-iterations)");
  add_perturbation_options(app, f.perturbations);
  add_output_options(app, f.output);
}

namespace {

// The shortest episode, s: ppo-train's bound on its task setting, one control step.
constexpr double kMinEpisodeSeconds = 0.02;

// "LO,HI" with min <= LO <= HI <= max, for setting `key`; BadValue otherwise.
std::array<double, 2> parse_range(const std::string& text, const std::string& key, double min, double max) {
  double lo = 0, hi = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf%c", &lo, &hi, &tail) != 2 || !std::isfinite(lo) || !std::isfinite(hi))
    throw BadValue(key, text, "expected LO,HI (e.g. 0.25,1.25)");
  if (lo < min || hi > max || lo > hi) {
    throw BadValue(key, text, "expected " + number_text(min) + " <= LO <= HI <= " + number_text(max));
  }
  return {lo, hi};
}

// The episode count and the spans in seconds within their bounds (core/limits.hpp), so that every one converts to
// a whole number of control steps (past them a run would never end, or overflow into one-step episodes).
void check_spans(const eval::RolloutOptions& o) {
  const std::string hour = number_text(kMaxEpisodeSeconds);
  if (o.episodes_per_tile < 1 || o.episodes_per_tile > kMaxEpisodesPerTile)
    throw BadValue("episodes-per-tile", std::to_string(o.episodes_per_tile),
                   "expected 1 to " + std::to_string(kMaxEpisodesPerTile));
  if (!(o.episode_length == 0 || (o.episode_length >= kMinEpisodeSeconds && o.episode_length <= kMaxEpisodeSeconds)))
    throw BadValue("episode-length", number_text(o.episode_length),
                   "expected " + number_text(kMinEpisodeSeconds) + " to " + hour + " seconds (0: the controller's own), as "
                   "ppo-train's");
  if (!(o.history <= kMaxHistorySeconds) || (o.history_every > 0 && !(o.history > 0)))
    throw BadValue("history", number_text(o.history),
                   "expected a window of more than 0 and at most " + number_text(kMaxHistorySeconds) + " seconds");
  if (!(o.history_every >= 0 && o.history_every <= kMaxEpisodeSeconds))
    throw BadValue("history-every", number_text(o.history_every), "expected 0 (none) to " + hour + " seconds");
}

}  // namespace

void finish_episode_options(const CLI::App& app, EpisodeFlags& f) {
  if (!f.levels.empty() || app.count("--levels")) f.options.levels = eval::parse_int_list(f.levels, "levels");
  if (!f.tiles.empty() || app.count("--tiles")) f.options.tiles = eval::parse_int_list(f.tiles, "tiles");
  for (int l : f.options.levels)
    if (l < 1) throw BadValue("levels", "levels start at 1");
  if (!f.shard.empty()) {
    int i = -1, n = 0;
    char tail = 0;
    if (std::sscanf(f.shard.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || n > 1000000 || i < 0 || i >= n)
      throw BadValue("shard", f.shard, "expected I/N with 0 <= I < N (e.g. 0/4)");
    f.options.shard = i;
    f.options.shards = n;
  }
  check_spans(f.options);
  // The bounds of the task's own keys (friction-min/max, added-mass-min/max in lib/task/settings.cpp).
  if (!f.friction_range.empty() || app.count("--friction-range"))
    f.options.friction_range = parse_range(f.friction_range, "friction-range", 0.01, 10);
  if (!f.added_mass_range.empty() || app.count("--added-mass-range"))
    f.options.added_mass_range = parse_range(f.added_mass_range, "added-mass-range", 0, 100);
  f.options.engine = sim::parse_engine(f.engine, "engine");
  if (!f.mujoco.empty() || app.count("--mujoco")) {
    if (f.options.engine != sim::Engine::Mujoco)
      throw BadValue("mujoco", f.mujoco, "sets MuJoCo's modelling: it needs " + BadValue::ref("engine") + " mujoco");
    f.options.mujoco = sim::parse_mujoco_settings(f.mujoco, "mujoco");
  }
  f.options.perturbations = f.perturbations;
  f.options.perturbations_given = given_perturbations(app);
}

CLI::Option* add_obs_in_option(CLI::App& app, std::string& path) {
  return app.add_option("--obs-in", path,
                        "Run the controller outside the simulator: read one observation record a control step from "
                        "FILE (- for stdin, or a FIFO: wheely-sim --mode pipe's states, a robot's driver) and "
                        "write its action record at once to -o (a wheely.actions stream); no terrain, no episodes");
}

void refuse_episode_options(const CLI::App& app, const std::string& instead) {
  for (const char* flag : {"--terrain", "--episodes-per-tile", "--levels", "--tiles", "--seed", "--threads",
                           "--summary-only", "--history", "--history-every", "--episode-length", "--domain-randomization",
                           "--friction-range", "--added-mass-range", "--physics-dt", "--shard", "--engine",
                           "--mujoco"})
    if (app.count(flag))
      throw UsageError(std::string(flag) + " sets up the simulated episodes; with " + instead +
                       " the controller runs outside the simulator: drop it");
  // The perturbations act on the simulated robot and its sensors, which the records read in their place come from.
  const std::vector<std::string> perturbations = given_perturbations(app);
  if (!perturbations.empty())
    throw UsageError("--" + perturbations.front() + " perturbs the simulated robot; with " + instead +
                     " the controller runs outside the simulator: drop it");
}

}  // namespace wh::app
