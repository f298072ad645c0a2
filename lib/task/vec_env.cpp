#include "task/vec_env.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>

#include "io/error.hpp"
#include "sim/ode_runtime.hpp"

namespace wh::task {

VecEnv::VecEnv(std::shared_ptr<const robot::Model> model, const sim::SimConfig& sim_config,
               const TaskConfig& task_config, std::shared_ptr<const terrain::TerrainSet> terrain, int num_envs,
               uint64_t seed)
    : terrain_(std::move(terrain)), cfg_(task_config) {
  if (num_envs < 1) throw UsageError("number of environments must be >= 1");
  if (terrain_->pieces.empty()) throw Error("terrain stream has no tiles");
  if (terrain_->mode == "grid") {
    rows_ = std::max(1, terrain_->rows);
    cols_ = std::max(1, terrain_->cols);
    if (static_cast<size_t>(rows_ * cols_) != terrain_->pieces.size())
      throw Error("terrain grid: " + std::to_string(terrain_->pieces.size()) + " tiles for " + std::to_string(rows_) +
                  " x " + std::to_string(cols_));
    first_level_ = terrain_->pieces[0].level;
  } else {
    throw UsageError("training needs a terrain grid (terrain-gen --type), not a course");
  }
  for (const terrain::Piece& p : terrain_->pieces) grounds_.push_back(sim::Ground::from_piece(p, sim_config.floor_depth));

  Rng master(seed);
  envs_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i) {
    envs_.push_back(std::make_unique<GoalEnv>(model, sim_config, cfg_, master.split(static_cast<uint64_t>(i)).next_u64()));
    curriculum_rng_.push_back(master.split(static_cast<uint64_t>(num_envs + i)));
  }
  row_.assign(num_envs, 0);
  col_.assign(num_envs, 0);
  int initial = std::min(cfg_.initial_levels, rows_);
  for (int i = 0; i < num_envs; ++i) {
    row_[i] = i % initial;
    col_[i] = (i / initial) % cols_;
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
  int tile = row_[i] * cols_ + col_[i];
  envs_[i]->reset(terrain_->pieces[tile], grounds_[tile], first_level_ + row_[i]);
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
  if (s.success) {
    if (row_[i] + 1 >= rows_) row_[i] = rows_ > 1 ? static_cast<int>(curriculum_rng_[i].below(static_cast<uint64_t>(rows_ - 1))) : 0;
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
      f.tile = row_[i] * cols_ + col_[i];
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
  std::vector<double> row = f.numbers("row", size()), col = f.numbers("col", size());
  const msgpack::object& rng = f.get("curriculum_rng");
  if (rng.type != msgpack::type::ARRAY || rng.via.array.size != 4u * size()) f.fail("curriculum_rng", "4 words per environment");
  std::vector<io::Fields> envs = f.maps("envs");
  if (envs.size() != static_cast<size_t>(size())) f.fail("envs", std::to_string(size()) + " environment states");
  for (int i = 0; i < size(); ++i) {
    row_[i] = static_cast<int>(row[i]);
    col_[i] = static_cast<int>(col[i]);
    if (row_[i] < 0 || row_[i] >= rows_ || col_[i] < 0 || col_[i] >= cols_) f.fail("row", "tiles inside this terrain grid");
    std::array<uint64_t, 4> s{};
    for (int w = 0; w < 4; ++w) {
      const msgpack::object& o = rng.via.array.ptr[4 * i + w];
      if (o.type != msgpack::type::POSITIVE_INTEGER) f.fail("curriculum_rng", "unsigned integers");
      s[w] = o.via.u64;
    }
    curriculum_rng_[i].set_state(s);
    int tile = row_[i] * cols_ + col_[i];
    envs_[i]->load_state(envs[i], terrain_->pieces[tile], grounds_[tile]);
  }
  std::vector<float> obs = f.floats("obs", obs_.size());
  std::copy(obs.begin(), obs.end(), obs_.begin());
}

double VecEnv::mean_level() const {
  double s = 0;
  for (int r : row_) s += first_level_ + r;
  return s / static_cast<double>(row_.size());
}

}  // namespace wh::task
