// Many GoalEnvs stepped in parallel with the curriculum (promote, demote, revisit a lower level).
#include "task/vec_env.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "sim/ode_runtime.hpp"
#include "task/privileged.hpp"

namespace wh::task {

VecEnv::VecEnv(std::shared_ptr<const robot::Model> model, const sim::SimConfig& sim_config,
               const TaskConfig& task_config, std::shared_ptr<const terrain::TerrainSet> terrain, int num_envs,
               uint64_t seed)
    : VecEnv(std::move(model), sim_config, task_config, std::vector{std::move(terrain)}, num_envs, seed) {}

VecEnv::VecEnv(std::shared_ptr<const robot::Model> model, const sim::SimConfig& sim_config,
               const TaskConfig& task_config, std::vector<std::shared_ptr<const terrain::TerrainSet>> grids,
               int num_envs, uint64_t seed)
    : cfg_(task_config) {
  if (num_envs < 1) throw BadValue("num-envs", "expected at least 1");
  if (grids.empty()) throw BadValue("terrain", "training needs at least one terrain grid");
  if (static_cast<int>(grids.size()) > num_envs)
    throw BadValue("num-envs", std::to_string(num_envs),
                   std::to_string(grids.size()) + " terrain grids need at least as many environments");
  for (auto& set : grids) {
    if (set->pieces.empty()) throw Error("terrain stream has no tiles");
    if (set->mode == "course")
      throw BadValue("terrain", "training needs a terrain grid (of tiles or of random courses), not one course");
    Grid g;
    g.rows = std::max(1, set->rows);
    g.cols = std::max(1, set->cols);
    if (g.rows * g.cols != set->tile_count())
      throw Error("terrain grid: " + std::to_string(set->tile_count()) + " tiles for " + std::to_string(g.rows) +
                  " x " + std::to_string(g.cols));
    g.first_level = set->start_piece(0).level;
    g.first_ground = grounds_.size();
    for (int t = 0; t < set->tile_count(); ++t) {
      grounds_.push_back(sim::Ground::from_pieces(set->world(t), sim_config.floor_depth));
      starts_.push_back(&set->start_piece(t));
      worlds_.push_back(set->world(t));
    }
    g.set = std::move(set);
    grids_.push_back(std::move(g));
  }

  Rng master(seed);
  envs_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i) {
    envs_.push_back(std::make_unique<GoalEnv>(model, sim_config, cfg_, master.split(static_cast<uint64_t>(i)).next_u64()));
    curriculum_rng_.push_back(master.split(static_cast<uint64_t>(num_envs + i)));
  }
  row_.assign(num_envs, 0);
  col_.assign(num_envs, 0);
  const int k = grid_count();
  for (int i = 0; i < num_envs; ++i) {
    const Grid& g = grids_[grid_of(i)];
    int initial = std::min(cfg_.initial_levels, g.rows);
    int j = i / k;  // index among this grid's environments
    row_[i] = j % initial;
    col_[i] = (j / initial) % g.cols;
  }
  obs_.assign(static_cast<size_t>(num_envs) * kObsSize, 0.f);
  rewards_.assign(num_envs, 0.f);
  dones_.assign(num_envs, 0);
  timeouts_.assign(num_envs, 0);
  results_.resize(num_envs);
  ended_.assign(num_envs, 0);
  pending_.resize(num_envs);
  finished_.reserve(num_envs);
}

void VecEnv::start_episode(int i) {
  const Grid& g = grids_[grid_of(i)];
  int tile = tile_of(i);
  envs_[i]->reset(*starts_[g.first_ground + tile], grounds_[g.first_ground + tile], g.first_level + row_[i]);
  std::memcpy(&obs_[static_cast<size_t>(i) * kObsSize], envs_[i]->observation(), sizeof(float) * kObsSize);
}

void VecEnv::reset_all() {
#pragma omp parallel for schedule(dynamic, 4)  // robots cost unequal time; each is independent
  for (int i = 0; i < size(); ++i) {
    sim::ode::ensure_thread();
    start_episode(i);
    if (cfg_.random_start_time)
      envs_[i]->set_elapsed_steps(static_cast<long long>(curriculum_rng_[i].below(static_cast<uint64_t>(envs_[i]->max_steps()))));
  }
  finished_.clear();
}

void VecEnv::update_curriculum(int i, const EpisodeStats& s) {
  if (!cfg_.curriculum) return;
  const int rows = grids_[grid_of(i)].rows;
  if (s.success) {
    if (row_[i] + 1 >= rows) row_[i] = rows > 1 ? static_cast<int>(curriculum_rng_[i].below(static_cast<uint64_t>(rows - 1))) : 0;
    else ++row_[i];
  } else if (s.distance_covered() < cfg_.demote_fraction * s.start_distance) {
    row_[i] = std::max(0, row_[i] - 1);
  }
}

void VecEnv::step(const float* actions) {
#pragma omp parallel for schedule(dynamic, 4)  // robots cost unequal time; each is independent
  for (int i = 0; i < size(); ++i) {
    sim::ode::ensure_thread();
    StepResult r = envs_[i]->step(actions + static_cast<size_t>(i) * kActionSize);
    results_[i] = r;
    rewards_[i] = static_cast<float>(r.reward);
    dones_[i] = r.done;
    timeouts_[i] = r.timeout;
    ended_[i] = r.done;
    if (r.done) {
      Finished& f = pending_[i];
      f.env = i;
      f.tile = tile_of(i);
      f.reason = r.reason;
      f.stats = envs_[i]->episode();
      update_curriculum(i, f.stats);
      start_episode(i);
    } else {
      std::memcpy(&obs_[static_cast<size_t>(i) * kObsSize], envs_[i]->observation(), sizeof(float) * kObsSize);
    }
  }
  finished_.clear();
  term_sums_.fill(0.0);
  for (int i = 0; i < size(); ++i) {
    if (ended_[i]) finished_.push_back(pending_[i]);
    for (int t = 0; t < kTermCount; ++t) term_sums_[t] += results_[i].terms[t];
  }
}

io::Map VecEnv::save_state() const {
  io::Map m;
  m.put("count", size());
  if (grid_count() > 1) m.put("grids", grid_count());  // absent for one grid: one-grid checkpoints keep their bytes
  m.put("row", row_);
  m.put("col", col_);
  std::vector<uint64_t> rng;
  for (const Rng& r : curriculum_rng_)
    for (uint64_t w : r.state()) rng.push_back(w);
  m.put("curriculum_rng", rng);
  m.put("obs", obs_);
  std::vector<io::Map> envs;
  for (const auto& e : envs_) envs.push_back(e->save_state());
  m.put("envs", envs);
  return m;
}

void VecEnv::load_state(const io::Fields& f) {
  if (f.integer("count") != size())
    f.fail("count", std::to_string(size()) + " environments (the checkpoint was made with another --num-envs)");
  if ((f.has("grids") ? f.integer("grids") : 1) != grid_count())
    f.fail("grids", std::to_string(grid_count()) + " terrain grids (the checkpoint was made on another number of them)");
  std::vector<double> row = f.numbers("row", size()), col = f.numbers("col", size());
  const msgpack::object& rng = f.get("curriculum_rng");
  if (rng.type != msgpack::type::ARRAY || rng.via.array.size != 4u * size()) f.fail("curriculum_rng", "4 words per environment");
  std::vector<io::Fields> envs = f.maps("envs");
  if (envs.size() != static_cast<size_t>(size())) f.fail("envs", std::to_string(size()) + " environment states");
  for (int i = 0; i < size(); ++i) {
    row_[i] = static_cast<int>(row[i]);
    col_[i] = static_cast<int>(col[i]);
    const Grid& g = grids_[grid_of(i)];
    if (row_[i] < 0 || row_[i] >= g.rows || col_[i] < 0 || col_[i] >= g.cols) f.fail("row", "tiles inside this terrain grid");
    std::array<uint64_t, 4> s{};
    for (int w = 0; w < 4; ++w) {
      const msgpack::object& o = rng.via.array.ptr[4 * i + w];
      if (o.type != msgpack::type::POSITIVE_INTEGER) f.fail("curriculum_rng", "unsigned integers");
      s[w] = o.via.u64;
    }
    curriculum_rng_[i].set_state(s);
    int tile = tile_of(i);
    envs_[i]->load_state(envs[i], *starts_[g.first_ground + tile], grounds_[g.first_ground + tile]);
  }
  std::vector<float> obs = f.floats("obs", obs_.size());
  std::copy(obs.begin(), obs.end(), obs_.begin());
}

terrain::Kind VecEnv::kind_under(int i) const {
  const sim::State& st = envs_[static_cast<size_t>(i)]->sim().state();
  const std::vector<const terrain::Piece*>& world = world_of(i);
  return terrain::kind_at(terrain::piece_under(world, st.base_pos[0], st.base_pos[1]), st.base_pos[0]);
}

bool VecEnv::onto_kind(int i, double d) const {
  const sim::State& st = envs_[static_cast<size_t>(i)]->sim().state();
  const double x = st.base_pos[0] - d;
  const terrain::Piece& p = terrain::piece_under(world_of(i), x, st.base_pos[1]);
  if (p.kind == "tile" && x <= p.spawn.max[0]) return false;
  return terrain::kind_at(p, x) == kind_under(i);
}

void VecEnv::privileged_into(float* out) const {
  for (int i = 0; i < size(); ++i)
    write_privileged(envs_[static_cast<size_t>(i)]->sim(), world_of(i), out + static_cast<size_t>(i) * kPrivilegedSize);
}

std::vector<terrain::Kind> VecEnv::kinds() const {
  std::array<bool, terrain::kKindCount> seen{};
  for (const std::vector<const terrain::Piece*>& world : worlds_)
    for (const terrain::Piece* p : world) {
      if (const int k = terrain::kind_index({p->type, p->direction}); k >= 0) seen[static_cast<size_t>(k)] = true;
      if (p->approach)
        if (const int k = terrain::kind_index({p->approach->type, p->approach->direction}); k >= 0)
          seen[static_cast<size_t>(k)] = true;
    }
  std::vector<terrain::Kind> out;
  for (int k = 0; k < terrain::kKindCount; ++k)
    if (seen[static_cast<size_t>(k)]) out.push_back(terrain::all_kinds()[static_cast<size_t>(k)]);
  return out;
}

double VecEnv::mean_level() const {
  double s = 0;
  for (int i = 0; i < size(); ++i) s += level_of(i);
  return s / static_cast<double>(row_.size());
}

double VecEnv::mean_level_of_grid(int grid) const {
  double s = 0;
  int n = 0;
  for (int i = grid; i < size(); i += grid_count(), ++n) s += level_of(i);
  return n ? s / n : 0.0;
}

}  // namespace wh::task
