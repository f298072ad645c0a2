// Many independent worlds stepped together in one static OpenMP loop, buffers allocated up front.
#include "sim/batch.hpp"

#include <omp.h>

#include "core/rng.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "sim/ode_runtime.hpp"

namespace wh::sim {

Solver resolve_solver(Solver requested, int threads) {
  if (requested == Solver::Auto || requested == Solver::WorldStep) return Solver::WorldStep;
  if (threads > 1 && !ode::reorder_is_per_world())
    throw BadValue("solver", "quickstep", "not reproducible in several threads with this ODE build (its row "
                                          "reordering could not be made per-world): use worldstep or one thread");
  return Solver::QuickStep;
}

Batch::Batch(std::shared_ptr<const robot::Model> model, const SimConfig& config,
             const std::vector<std::shared_ptr<const Ground>>& grounds, size_t count, int threads, uint64_t seed) {
  if (count == 0) throw UsageError("a batch needs at least one environment");
  if (threads < 1) throw BadValue("threads", "expected at least 1");
  if (grounds.size() != 1 && grounds.size() != count)
    throw UsageError("a batch needs one ground, or one per environment (" + std::to_string(count) + ")");
  if (threads > 1 && model->has_meshes())
    throw UsageError(model->path + ": mesh collision shapes cannot be simulated in several threads (ODE's trimesh "
                     "collider shares one cache in this build): use one thread or primitive shapes");
  threads_ = threads;
  solver_ = resolve_solver(config.solver, threads);
  SimConfig cfg = config;
  cfg.solver = solver_;
  ode::ensure_initialized();
  Rng root(seed);
  worlds_.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    Rng r = root.split(i);
    worlds_.push_back(std::make_unique<World>(model, cfg, grounds.size() == 1 ? grounds[0] : grounds[i], r.next_u64()));
  }
  action_size_ = worlds_[0]->action_size();
  spawns_.assign(count, Spawn{});
  blown_.assign(count, 0);
}

void Batch::reset(size_t i, const Spawn& spawn) {
  worlds_.at(i)->reset(spawn);
  spawns_[i] = spawn;
  blown_[i] = 0;
}

void Batch::set_actions(const double* actions) {
  for (size_t i = 0; i < worlds_.size(); ++i) worlds_[i]->set_action(actions + i * action_size_);
}

void Batch::step() {
  const long n = static_cast<long>(worlds_.size());
#pragma omp parallel num_threads(threads_)
  {
    ode::ensure_thread();
#pragma omp for schedule(dynamic, 2)  // worlds cost unequal time; each is independent
    for (long i = 0; i < n; ++i) {
      World& w = *worlds_[i];
      w.step();
      blown_[i] = w.blown_up() ? 1 : 0;
      if (blown_[i]) w.reset(spawns_[i]);
    }
  }
  for (uint8_t b : blown_) total_blow_ups_ += b;
}

}  // namespace wh::sim
