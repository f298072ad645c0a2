// Many GoalEnvs on one or several terrain grids (of tiles, or of random mixed courses), stepped in parallel (OpenMP), with the game-inspired
// curriculum: promote on success, demote when less than half the distance was covered, and after the top
// level go back to a random lower one. With several grids (one per terrain kind), environment i trains on
// grid i % K and its curriculum moves over that grid's rows alone. Physics only: inference and learning live
// elsewhere.
#pragma once
#include <memory>
#include <vector>

#include "sim/ground.hpp"
#include "task/goal_env.hpp"

namespace wh::task {

// A finished episode, reported in environment order after each step.
struct Finished {
  int env = 0;
  int tile = 0;
  EndReason reason = EndReason::None;
  EpisodeStats stats;
};

class VecEnv {
 public:
  VecEnv(std::shared_ptr<const robot::Model> model, const sim::SimConfig& sim_config, const TaskConfig& task_config,
         std::shared_ptr<const terrain::TerrainSet> terrain, int num_envs, uint64_t seed);
  // Several grids: environment i on grids[i % grids.size()]. One grid gives exactly the one-grid constructor.
  VecEnv(std::shared_ptr<const robot::Model> model, const sim::SimConfig& sim_config, const TaskConfig& task_config,
         std::vector<std::shared_ptr<const terrain::TerrainSet>> grids, int num_envs, uint64_t seed);

  int size() const { return static_cast<int>(envs_.size()); }
  int rows() const { return grids_[0].rows; }
  int grid_count() const { return static_cast<int>(grids_.size()); }
  int grid_of(int env) const { return env % grid_count(); }
  // Start every environment on its initial level (levels spread evenly over the first initial_levels rows).
  void reset_all();
  // Step all environments: actions is size() x kActionSize, row-major. Finished environments are reset at once,
  // so obs holds the first observation of their next episode. Allocation-free once running (except a tile change).
  void step(const float* actions);
  const float* observations() const { return obs_.data(); }  // size() x kObsSize
  const float* rewards() const { return rewards_.data(); }
  const uint8_t* dones() const { return dones_.data(); }
  const uint8_t* timeouts() const { return timeouts_.data(); }
  const std::vector<Finished>& finished() const { return finished_; }
  // Reward terms summed over this step's environments (for the log).
  const std::array<double, kTermCount>& term_sums() const { return term_sums_; }
  // Mean curriculum level over the environments (1-based Table II level).
  double mean_level() const;
  // Mean level over the environments of one grid.
  double mean_level_of_grid(int grid) const;
  int level_of(int env) const { return grids_[grid_of(env)].first_level + row_[env]; }
  const GoalEnv& env(int i) const { return *envs_[i]; }
  // The terrain kind under robot i now (the privileged label a distillation teacher is chosen by).
  terrain::Kind kind_under(int i) const;
  // Whether robot i has come at least d metres onto the ground of the kind under it: the point d behind its base
  // (along the tiles' x) is of that kind too, and not on a tile's (flat) spawn strip.
  bool onto_kind(int i, double d) const;
  // Every robot's privileged values (size() x kPrivilegedSize, task/privileged.hpp): what an asymmetric critic reads.
  void privileged_into(float* out) const;
  // Every kind a robot of this run can stand on (each tile's pieces and approaches), in all_kinds() order.
  std::vector<terrain::Kind> kinds() const;
  // Every environment's episode and curriculum state, for checkpoints that resume exactly.
  io::Map save_state() const;
  void load_state(const io::Fields& f);

 private:
  void start_episode(int i);
  void update_curriculum(int i, const EpisodeStats& stats);

  // One training grid: its tiles, shape, first level and where its tiles' grounds start in grounds_.
  struct Grid {
    std::shared_ptr<const terrain::TerrainSet> set;
    int rows = 1, cols = 1, first_level = 1;
    size_t first_ground = 0;
  };
  int tile_of(int env) const { return row_[env] * grids_[grid_of(env)].cols + col_[env]; }
  // The pieces of robot env's tile now.
  const std::vector<const terrain::Piece*>& world_of(int env) const {
    return worlds_[grids_[static_cast<size_t>(grid_of(env))].first_ground + static_cast<size_t>(tile_of(env))];
  }

  TaskConfig cfg_;
  std::vector<Grid> grids_;
  std::vector<std::shared_ptr<const sim::Ground>> grounds_;  // one per tile of every grid, shared by every env on it
  std::vector<const terrain::Piece*> starts_;                // per tile, as grounds_: where its episodes start
  std::vector<std::vector<const terrain::Piece*>> worlds_;   // per tile, as grounds_: its pieces
  std::vector<std::unique_ptr<GoalEnv>> envs_;
  std::vector<int> row_, col_;
  std::vector<Rng> curriculum_rng_;
  std::vector<float> obs_, rewards_;
  std::vector<uint8_t> dones_, timeouts_;
  std::vector<StepResult> results_;
  std::vector<uint8_t> ended_;
  std::vector<Finished> pending_;   // per env, filled in the parallel loop
  std::vector<Finished> finished_;  // gathered in env order
  std::array<double, kTermCount> term_sums_{};
};

}  // namespace wh::task
