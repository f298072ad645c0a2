// N independent worlds stepped together: one world per environment, an OpenMP loop with a static schedule
// (so results never depend on timing), every buffer allocated up front. Physics only: no inference, no learning.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/world.hpp"

namespace wh::sim {

class Batch {
 public:
  // grounds: one shared by every environment, or one per environment. Environment i gets seed split from `seed`.
  Batch(std::shared_ptr<const robot::Model> model, const SimConfig& config,
        const std::vector<std::shared_ptr<const Ground>>& grounds, size_t count, int threads, uint64_t seed);

  size_t size() const { return worlds_.size(); }
  size_t action_size() const { return action_size_; }
  int threads() const { return threads_; }
  Solver solver() const { return solver_; }
  World& env(size_t i) { return *worlds_[i]; }
  const World& env(size_t i) const { return *worlds_[i]; }
  const State& state(size_t i) const { return worlds_[i]->state(); }

  // Reset environment i and remember the spawn: a blown-up environment is reset to it automatically.
  void reset(size_t i, const Spawn& spawn);
  // Policy actions for all environments, row-major (size() x action_size()).
  void set_actions(const double* actions);
  // One control step of every environment in parallel. Environments that blew up are reset to their last spawn
  // and reported by blown_up(i) until the next step.
  void step();
  bool blown_up(size_t i) const { return blown_[i] != 0; }
  size_t blow_ups() const { return total_blow_ups_; }

 private:
  std::vector<std::unique_ptr<World>> worlds_;
  std::vector<Spawn> spawns_;
  std::vector<uint8_t> blown_;
  size_t action_size_ = 0;
  int threads_ = 1;
  Solver solver_ = Solver::WorldStep;
  size_t total_blow_ups_ = 0;
};

// The solver a batch of `threads` threads uses for a requested one: Auto picks WorldStep; QuickStep in several
// threads is allowed only when its row reordering is per-world (otherwise results would depend on timing).
Solver resolve_solver(Solver requested, int threads);

}  // namespace wh::sim
