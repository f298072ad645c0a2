#include "rl/trainer.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <utility>

#include "io/error.hpp"
#include "io/limits.hpp"
#include "io/stream.hpp"
#include "task/settings.hpp"

namespace wh::rl {

namespace {
// "52-128-64-32-16 elu", for messages.
std::string describe(const nn::MlpSpec& s) {
  std::string out = std::to_string(s.inputs);
  for (int h : s.hidden) out += "-" + std::to_string(h);
  return out + "-" + std::to_string(s.outputs) + " " + nn::activation_name(s.activation);
}

// Checks that a checkpoint's settings map (sim or task) is the run's, naming the first setting that differs.
void check_same_settings(const io::Fields& f, const char* key, const io::Map& run) {
  const std::string bytes = run.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  const msgpack::object& want = oh.get();
  const msgpack::object& got = f.get(key);
  if (got.type != msgpack::type::MAP) f.fail(key, "a map of settings");
  for (uint32_t i = 0; i < want.via.map.size; ++i) {
    const msgpack::object_kv& kv = want.via.map.ptr[i];
    const std::string_view name(kv.key.via.str.ptr, kv.key.via.str.size);
    const msgpack::object* have = nullptr;
    for (uint32_t j = 0; j < got.via.map.size && !have; ++j) {
      const msgpack::object& k = got.via.map.ptr[j].key;
      if (k.type == msgpack::type::STR && std::string_view(k.via.str.ptr, k.via.str.size) == name)
        have = &got.via.map.ptr[j].val;
    }
    if (have && *have == kv.val) continue;
    std::string was = "absent", now;
    if (have) io::to_json(*have, was = "");
    io::to_json(kv.val, now);
    f.fail(key, "this run's settings, but its " + std::string(name) + " is " + was + " and this run's " + now +
                    " (resume with the settings the run was started with)");
  }
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Trainer::Trainer(const TrainOptions& options, const PpoConfig& ppo, const ActorCriticSpec& net,
                 const sim::SimConfig& sim, const task::TaskConfig& task, std::shared_ptr<const robot::Model> model,
                 std::string urdf_xml, std::vector<std::shared_ptr<const terrain::TerrainSet>> terrains,
                 std::vector<std::string> terrain_labels)
    : opt_(options), ppo_cfg_(ppo), sim_cfg_(sim), task_cfg_(task), model_(std::move(model)),
      urdf_xml_(std::move(urdf_xml)), terrain_labels_(std::move(terrain_labels)), rng_(options.seed) {
  if (terrain_labels_.size() != terrains.size()) throw Error("trainer: one label per terrain grid expected");
  terrain_label_ = terrain_labels_.size() == 1 ? terrain_labels_[0] : "mixed";
  if (opt_.critic_warmup < 0) throw UsageError("critic-warmup must be >= 0");
  ppo_cfg_.validate("ppo");
  sim_cfg_.validate();
  task_cfg_.validate();
  if (opt_.num_envs < ppo_cfg_.minibatches)
    throw UsageError("num-envs (" + std::to_string(opt_.num_envs) + ") must be at least the number of minibatches");
  Rng env_seed = rng_.split(1);
  venv_ = std::make_unique<task::VecEnv>(model_, sim_cfg_, task_cfg_, std::move(terrains), opt_.num_envs,
                                         env_seed.next_u64());
  ActorCriticSpec spec = net;
  spec.obs_dim = task::kObsSize;
  spec.action_dim = task::kActionSize;
  Rng init = rng_.split(2);
  ac_ = std::make_unique<ActorCritic>(spec, init);
  ac_->reserve(std::max(opt_.num_envs, opt_.num_envs * ppo_cfg_.steps_per_env / ppo_cfg_.minibatches));
  int batch = opt_.num_envs * ppo_cfg_.steps_per_env;
  ppo_ = std::make_unique<Ppo>(ppo_cfg_, *ac_, batch);
  storage_ = RolloutStorage(ppo_cfg_.steps_per_env, opt_.num_envs, task::kObsSize, 0, task::kActionSize);
  normalizer_ = nn::RunningNormalizer(task::kObsSize, opt_.normalizer);
  obs_norm_.resize(task::kObsSize, opt_.num_envs);
  last_values_.resize(opt_.num_envs);
  venv_->reset_all();
  if (opt_.normalize_obs) normalizer_.update(nn::ConstMatrixMap(venv_->observations(), task::kObsSize, opt_.num_envs));
}

void Trainer::warm_start(const nn::Mlp& actor, const std::vector<float>& action_std,
                         const nn::RunningNormalizer& normalizer) {
  nn::Mlp& mine = ac_->actor();
  const nn::MlpSpec& a = actor.spec();
  const nn::MlpSpec& b = mine.spec();
  if (a.inputs != b.inputs || a.outputs != b.outputs || a.hidden != b.hidden || a.activation != b.activation)
    throw UsageError("the initial policy's actor (" + describe(a) + ") differs from this run's (" + describe(b) +
                     "): give the same --hidden");
  if (action_std.size() != static_cast<size_t>(task::kActionSize))
    throw UsageError("the initial policy has " + std::to_string(action_std.size()) + " action stds, expected " +
                     std::to_string(task::kActionSize));
  if (normalizer.dim() != task::kObsSize) throw UsageError("the initial policy's normaliser is not 52 wide");
  std::copy(actor.params(), actor.params() + actor.param_count(), mine.params());
  for (int k = 0; k < task::kActionSize; ++k) ac_->std()[k] = action_std[static_cast<size_t>(k)];
  normalizer_ = normalizer;
}

void Trainer::normalize_into(const float* raw, nn::MatrixMap out) {
  nn::ConstMatrixMap in(raw, task::kObsSize, opt_.num_envs);
  if (opt_.normalize_obs) normalizer_.normalize(in, out);
  else out = in;
}

double Trainer::window_success_rate() const {
  if (window_.empty()) return 0.0;
  double s = 0;
  for (const auto& e : window_) s += e.success;
  return s / static_cast<double>(window_.size());
}

double Trainer::window_mean_reward() const {
  if (window_.empty()) return 0.0;
  double s = 0;
  for (const auto& e : window_) s += e.reward;
  return s / static_cast<double>(window_.size());
}

io::Map Trainer::run_iteration() {
  const int n = opt_.num_envs;
  const double t_start = now();
  double t_phys = 0, t_inf = 0;
  // Inference batches are small: Eigen's own threads would only wake and wait (and stall under load), so the
  // rollout's products run on one thread; the update's large minibatches use them all.
  const int update_threads = nn::threads();
  nn::set_threads(1);
  int finished = 0, successes = 0;
  std::array<double, task::kTermCount> step_terms{};
  for (int t = 0; t < ppo_cfg_.steps_per_env; ++t) {
    double t0 = now();
    nn::MatrixMap obs_t = storage_.obs(t);
    normalize_into(venv_->observations(), obs_t);
    ac_->act(obs_t, obs_t, rng_, storage_.actions(t), storage_.means(t), storage_.log_probs(t), storage_.values(t));
    storage_.set_stds(t, std::as_const(*ac_).std());
    double t1 = now();
    venv_->step(storage_.actions(t).data());
    double t2 = now();
    storage_.rewards(t) = nn::ConstRowVectorMap(venv_->rewards(), n);
    for (int i = 0; i < n; ++i) {
      storage_.dones(t)[i] = venv_->dones()[i];
      storage_.time_outs(t)[i] = venv_->timeouts()[i];
    }
    for (int k = 0; k < task::kTermCount; ++k) step_terms[k] += venv_->term_sums()[k];
    for (const task::Finished& f : venv_->finished()) {
      ++finished;
      successes += f.stats.success;
      window_.push_back({venv_->grid_of(f.env), f.stats.success, f.stats.reward, static_cast<double>(f.stats.steps),
                         static_cast<double>(f.stats.level), f.stats.terms});
      if (static_cast<int>(window_.size()) > opt_.log_window) window_.pop_front();
    }
    // During a critic warm-up the policy stays exactly the loaded one: its normaliser included.
    if (opt_.normalize_obs && iteration_ >= opt_.critic_warmup)
      normalizer_.update(nn::ConstMatrixMap(venv_->observations(), task::kObsSize, n));
    t_inf += t1 - t0;
    t_phys += t2 - t1;
  }
  double t3 = now();
  normalize_into(venv_->observations(), nn::MatrixMap(obs_norm_.data(), task::kObsSize, n));
  last_values_ = ac_->evaluate(obs_norm_);
  double t4 = now();
  t_inf += t4 - t3;
  nn::set_threads(update_threads);
  storage_.compute_returns(nn::ConstRowVectorMap(last_values_.data(), n), static_cast<float>(ppo_cfg_.gamma),
                           static_cast<float>(ppo_cfg_.lambda));
  // The actor's first update after a critic warm-up starts a fresh Adam: moments that only the critic filled
  // (zero for the actor, with a bias correction long gone) would make its first steps about 3x the learning rate.
  if (opt_.critic_warmup > 0 && iteration_ == opt_.critic_warmup) ppo_->optimizer().reset();
  PpoStats stats = ppo_->update(storage_, rng_, iteration_ >= opt_.critic_warmup);
  double t5 = now();
  ++iteration_;
  long long batch = static_cast<long long>(n) * ppo_cfg_.steps_per_env;
  samples_ += batch;
  times_ = {t_phys, t_inf, t5 - t4, t5 - t_start};

  double w_reward = 0, w_len = 0;
  std::array<double, task::kTermCount> w_terms{};
  for (const auto& e : window_) {
    w_reward += e.reward;
    w_len += e.length;
    for (int k = 0; k < task::kTermCount; ++k) w_terms[k] += e.terms[k];
  }
  double wn = window_.empty() ? 1.0 : static_cast<double>(window_.size());
  io::Map terms;
  io::Map step_term_means;
  for (int k = 0; k < task::kTermCount; ++k) {
    terms.put(task::term_name(k), w_terms[k] / wn);
    step_term_means.put(task::term_name(k), step_terms[k] / static_cast<double>(batch));
  }
  double std_mean = 0;
  for (int k = 0; k < task::kActionSize; ++k) std_mean += ac_->std()[k];
  std_mean /= task::kActionSize;

  io::Map rec;
  rec.put("iteration", iteration_);
  rec.put("samples", samples_);
  rec.put("mean_reward", w_reward / wn);
  rec.put("mean_step_reward", storage_.all_rewards().mean());
  rec.put("success_rate", window_success_rate());
  rec.put("episodes", finished);
  rec.put("iteration_success_rate", finished ? static_cast<double>(successes) / finished : 0.0);
  rec.put("mean_level", venv_->mean_level());
  if (venv_->grid_count() > 1) {
    // Per kind: its robots' mean level, and success over its episodes in the window.
    io::Map levels, success;
    for (int g = 0; g < venv_->grid_count(); ++g) {
      double wins = 0, count = 0;
      for (const auto& e : window_) {
        if (e.grid != g) continue;
        wins += e.success;
        count += 1;
      }
      levels.put(terrain_labels_[static_cast<size_t>(g)], venv_->mean_level_of_grid(g));
      success.put(terrain_labels_[static_cast<size_t>(g)], count > 0 ? wins / count : 0.0);
    }
    rec.put("mean_level_by_terrain", levels);
    rec.put("success_rate_by_terrain", success);
  }
  rec.put("mean_episode_length", w_len / wn * sim_cfg_.control_dt());
  rec.put("reward_terms", terms);
  rec.put("step_reward_terms", step_term_means);
  rec.put("value_loss", stats.value_loss);
  rec.put("surrogate_loss", stats.surrogate_loss);
  rec.put("entropy", stats.entropy);
  rec.put("kl", stats.kl);
  rec.put("clip_fraction", stats.clip_fraction);
  rec.put("grad_norm", stats.grad_norm);
  rec.put("learning_rate", stats.learning_rate);
  rec.put("action_std", std_mean);
  rec.put("samples_per_second", static_cast<double>(batch) / times_.total);
  rec.put("time_physics", times_.physics);
  rec.put("time_inference", times_.inference);
  rec.put("time_learning", times_.learning);
  rec.put("time_total", times_.total);
  return rec;
}

io::Map Trainer::policy_map() const {
  io::Map m;
  io::Map robot;
  robot.put("name", model_->name);
  robot.put("urdf", urdf_xml_);
  m.put("robot", robot);
  m.put("sim", task::to_map(sim_cfg_));
  m.put("task", task::to_map(task_cfg_));
  std::vector<std::string> obs_names(task::observation_names().begin(), task::observation_names().end());
  std::vector<std::string> act_names(robot::wheely_joint_names().begin(), robot::wheely_joint_names().end());
  m.put("observation_names", obs_names);
  m.put("action_names", act_names);
  m.put("normalize_obs", opt_.normalize_obs);
  m.put("normalizer", normalizer_.to_map());
  m.put("actor", ac_->actor().to_map());
  std::vector<float> stdv(ac_->std().data(), ac_->std().data() + task::kActionSize);
  m.put("action_std", stdv);
  io::Map training;
  training.put("terrain", terrain_label_);
  if (terrain_labels_.size() > 1) training.put("terrains", terrain_labels_);
  training.put("iterations", iteration_);
  training.put("samples", samples_);
  training.put("seed", opt_.seed);
  training.put("success_rate", window_success_rate());
  training.put("mean_level", venv_->mean_level());
  m.put("training", training);
  return m;
}

io::Map Trainer::checkpoint_map() const {
  io::Map m = policy_map();
  m.put("iteration", iteration_);
  m.put("samples_total", samples_);
  m.put("actor_critic", ac_->to_map());
  m.put("ppo", ppo_->state_to_map());
  auto st = rng_.state();
  m.put("rng", std::vector<uint64_t>(st.begin(), st.end()));
  m.put("envs", venv_->save_state());
  std::vector<io::Map> window;
  for (const auto& e : window_) {
    io::Map w;
    if (venv_->grid_count() > 1) w.put("grid", e.grid);
    w.put("success", e.success).put("reward", e.reward).put("length", e.length).put("level", e.level);
    w.put("terms", std::vector<double>(e.terms.begin(), e.terms.end()));
    window.push_back(w);
  }
  m.put("window", window);
  return m;
}

void Trainer::load_checkpoint(const io::Fields& f) {
  // Every field is checked against this run: a checkpoint of another robot, terrain or settings must not resume.
  const int64_t iteration = f.integer("iteration");
  if (iteration < 0 || iteration > io::kMaxIterations)
    f.fail("iteration", "a count of iterations in [0, " + std::to_string(io::kMaxIterations) + "], got " +
                            std::to_string(iteration));
  const int64_t samples = f.integer("samples_total");
  if (samples < 0) f.fail("samples_total", "a count of samples >= 0, got " + std::to_string(samples));
  if (f.map("robot").string("urdf") != urdf_xml_)
    f.fail("robot", "the robot of this run: the checkpoint was made with another URDF (robot '" +
                        f.map("robot").string("name") + "'; resume with the --robot the run was started with)");
  const io::Fields training = f.map("training");
  std::vector<std::string> grids{training.string("terrain")};
  if (const msgpack::object* list = training.find("terrains")) {
    if (list->type != msgpack::type::ARRAY) training.fail("terrains", "a list of terrain kinds");
    grids.clear();
    for (uint32_t i = 0; i < list->via.array.size; ++i) {
      const msgpack::object& o = list->via.array.ptr[i];
      if (o.type != msgpack::type::STR) training.fail("terrains", "a list of terrain kinds");
      grids.emplace_back(o.via.str.ptr, o.via.str.size);
    }
  }
  if (grids != terrain_labels_) {
    auto join = [](const std::vector<std::string>& v) {
      std::string out;
      for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
      return out;
    };
    f.fail("training", "the terrain grids of this run (" + join(terrain_labels_) + "), but it was made on the grids " +
                           join(grids) + " (resume with the -t grids the run was started with)");
  }
  const msgpack::object& seed = training.get("seed");
  if (seed.type != msgpack::type::POSITIVE_INTEGER || seed.via.u64 != opt_.seed)
    f.fail("training", "this run's --seed " + std::to_string(opt_.seed) + ", but it was made with another seed");
  check_same_settings(f, "sim", task::to_map(sim_cfg_));
  check_same_settings(f, "task", task::to_map(task_cfg_));
  iteration_ = static_cast<int>(iteration);
  samples_ = samples;
  ActorCritic loaded = ActorCritic::from_fields(f.map("actor_critic"));
  ac_->copy_params_from(loaded);
  ppo_->load_state(f.map("ppo"));
  normalizer_ = nn::RunningNormalizer::from_fields(f.map("normalizer"));
  const msgpack::object& rng_obj = f.get("rng");
  if (rng_obj.type != msgpack::type::ARRAY || rng_obj.via.array.size != 4) f.fail("rng", "four unsigned 64-bit integers");
  std::array<uint64_t, 4> s{};
  for (int i = 0; i < 4; ++i) {
    const msgpack::object& o = rng_obj.via.array.ptr[i];
    if (o.type != msgpack::type::POSITIVE_INTEGER) f.fail("rng", "four unsigned 64-bit integers");
    s[i] = o.via.u64;
  }
  rng_.set_state(s);
  venv_->load_state(f.map("envs"));
  window_.clear();
  for (const io::Fields& w : f.maps("window")) {
    EpisodeRecord e{};
    e.grid = w.has("grid") ? static_cast<int>(w.integer("grid")) : 0;
    if (e.grid < 0 || e.grid >= venv_->grid_count()) w.fail("grid", "a terrain grid of this run");
    e.success = w.boolean("success");
    e.reward = w.number("reward");
    e.length = w.number("length");
    e.level = w.number("level");
    std::vector<double> terms = w.numbers("terms", task::kTermCount);
    for (int k = 0; k < task::kTermCount; ++k) e.terms[k] = terms[k];
    window_.push_back(e);
  }
}

}  // namespace wh::rl
