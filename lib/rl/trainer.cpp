// The training loop: every robot's steps into the storage, the PPO or distillation update, the log record.
#include "rl/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <utility>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "io/stream.hpp"
#include "nn/softmax.hpp"
#include "task/observation.hpp"
#include "task/privileged.hpp"
#include "task/robot_file.hpp"
#include "task/settings.hpp"

namespace wh::rl {

namespace {
// "52-128-64-32-16 elu", for messages.
std::string describe(const nn::MlpSpec& s) {
  std::string out = std::to_string(s.inputs);
  for (int h : s.hidden) out += "-" + std::to_string(h);
  return out + "-" + std::to_string(s.outputs) + " " + nn::activation_name(s.activation);
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Trainer::Trainer(const TrainOptions& options, const PpoConfig& ppo, const ActorCriticSpec& net,
                 const sim::SimConfig& sim, const task::TaskConfig& task, std::shared_ptr<const robot::Model> model,
                 std::string urdf_xml, std::vector<std::shared_ptr<const terrain::TerrainSet>> terrains,
                 std::vector<std::string> terrain_labels, Comm* comm)
    : opt_(options), ppo_cfg_(ppo), sim_cfg_(sim), task_cfg_(task), model_(std::move(model)),
      urdf_xml_(std::move(urdf_xml)), terrain_labels_(std::move(terrain_labels)), rng_(options.seed) {
  if (comm == nullptr) {
    own_comm_ = std::make_unique<Comm>();
    comm = own_comm_.get();
  }
  comm_ = comm;
  if (opt_.num_envs % comm_->size() != 0)
    throw BadValue("num-envs", std::to_string(opt_.num_envs),
                   "must divide evenly over the " + std::to_string(comm_->size()) + " processes");
  local_envs_ = opt_.num_envs / comm_->size();
  if (terrain_labels_.size() != terrains.size()) throw Error("trainer: one label per terrain grid expected");
  terrain_label_ = terrain_labels_.size() == 1 ? terrain_labels_[0] : "mixed";
  if (opt_.critic_warmup < 0) throw BadValue("critic-warmup", "expected 0 or more iterations");
  ppo_cfg_.validate("ppo");
  sim_cfg_.validate();
  task_cfg_.validate();
  if (local_envs_ < ppo_cfg_.minibatches)
    throw BadValue("num-envs", std::to_string(opt_.num_envs),
                   "leaves " + std::to_string(local_envs_) + " environments a process, fewer than " +
                       BadValue::ref("minibatches") + " " + std::to_string(ppo_cfg_.minibatches));
  // Rank 0 draws exactly what one process would; other ranks simulate and sample from streams of their own. The
  // networks start from the same draw on every rank.
  Rng env_seed = rng_.split(1);
  uint64_t env_stream = env_seed.next_u64();
  if (comm_->rank() > 0) env_stream = Rng(env_stream).split(static_cast<uint64_t>(comm_->rank())).next_u64();
  venv_ = std::make_unique<task::VecEnv>(model_, sim_cfg_, task_cfg_, std::move(terrains), local_envs_, env_stream);
  ActorCriticSpec spec = net;
  spec.obs_dim = task::kObsSize;
  spec.action_dim = task::kActionSize;
  if (opt_.privileged_critic && comm_->size() > 1)
    throw BadValue("privileged-critic", "a privileged critic trains in one process (not under mpirun)");
  if (trains_gate()) {
    if (comm_->size() > 1) throw BadValue("gate-expert", "a gate trains in one process (not under mpirun)");
    gate_layout_.experts = static_cast<int>(opt_.gate_experts.size());
    gate_layout_.frames = opt_.gate_frames;
    gate_layout_.stride = opt_.gate_stride;
    gate_layout_.validate("gate");
    check_experts_fit(opt_.gate_experts, "gate-expert");
    spec.obs_dim = gate_layout_.input_rows();
    spec.experts = gate_layout_.experts;
    if (trains_experts()) {
      // Each expert's network reads its own normalised observation, in the rows after the gate's features.
      spec.obs_dim = gate_layout_.feature_rows();
      for (const control::GateExpert& e : opt_.gate_experts) {
        spec.expert_nets.push_back(e.policy->actor_spec);
        spec.obs_dim += e.policy->actor_spec.inputs;
      }
    }
    history_layout_ = gate_layout_.history();
    for (size_t k = 0; !trains_experts() && k < opt_.gate_experts.size(); ++k)
      gate_experts_.push_back(std::make_unique<control::PolicyController>(opt_.gate_experts[k].policy, local_envs_));
    expert_actions_.resize(static_cast<size_t>(local_envs_) * task::kActionSize);
    if (ppo_cfg_.gate_label_coef > 0) {
      if (opt_.gate_label_kinds.empty())
        throw BadValue("gate-label-kinds", "expected the kinds on which the gate is taught (" +
                                               BadValue::ref("gate-label-coef") + " is set)");
      labelled_expert_.fill(-1);
      for (const terrain::Kind k : opt_.gate_label_kinds) {
        const auto e = std::find_if(opt_.gate_experts.begin(), opt_.gate_experts.end(),
                                    [&](const control::GateExpert& g) { return g.kind == k; });
        if (e == opt_.gate_experts.end())
          throw BadValue("gate-label-kinds", terrain::kind_name(k), "a kind one of the gate's experts is for");
        labelled_expert_[static_cast<size_t>(terrain::kind_index(k))] = static_cast<int>(e - opt_.gate_experts.begin());
      }
      gate_labels_.assign(static_cast<size_t>(local_envs_) * static_cast<size_t>(ppo_cfg_.steps_per_env), -1);
    }
  } else if (ppo_cfg_.gate_label_coef > 0) {
    throw BadValue("gate-label-coef", "labels teach a gate: give --gate-expert or --init-gate too");
  }
  if (opt_.student) {
    if (trains_gate()) throw BadValue("student-frames", "a gate is not a student: give --gate-expert or --student-frames");
    history_layout_ = {opt_.student_frames, opt_.student_stride};
    history_layout_.validate("student");
    spec.obs_dim = history_layout_.rows();
    spec.encoder_frames = history_layout_.frames + 1;
  }
  if (distills()) {
    const char* flag = opt_.distill_gate ? "distill-gate" : "distill-expert";
    if (!opt_.student) throw BadValue(flag, "distillation teaches a student: give --student-frames too");
    if (comm_->size() > 1) throw BadValue(flag, "distillation runs in one process (not under mpirun)");
    if (opt_.distill_gate && !opt_.distill_experts.empty())
      throw BadValue("distill-gate", "one teacher: a gate or the experts of the kinds (--distill-expert), not both");
    const std::vector<control::GateExpert>& experts =
        opt_.distill_gate ? opt_.distill_gate->experts : opt_.distill_experts;
    check_experts_fit(experts, flag);
    teacher_of_kind_.fill(-1);
    for (const control::GateExpert& e : experts) {
      teacher_of_kind_[static_cast<size_t>(terrain::kind_index(e.kind))] = static_cast<int>(teachers_.size());
      teachers_.push_back(std::make_unique<control::PolicyController>(e.policy, local_envs_));
    }
    if (opt_.distill_gate) {
      const control::Gate& g = *opt_.distill_gate;
      teacher_history_ = control::FrameHistory(g.layout.history(), local_envs_);
      teacher_gate_ = nn::Mlp(g.actor_spec);
      std::copy(g.actor_params.begin(), g.actor_params.end(), teacher_gate_.params());
      teacher_gate_.reserve(local_envs_);
      teacher_features_.resize(g.layout.feature_rows(), local_envs_);
      teacher_weights_.resize(g.layout.experts, local_envs_);
    } else {
      for (const terrain::Kind k : venv_->kinds())
        if (teacher_of_kind_[static_cast<size_t>(terrain::kind_index(k))] < 0)
          throw BadValue("distill-expert", "the terrain has " + terrain::kind_name(k) +
                                               " ground, and no expert of that kind was given to teach it");
    }
    expert_actions_.resize(static_cast<size_t>(local_envs_) * task::kActionSize);
    kind_under_.resize(static_cast<size_t>(local_envs_));
    targets_.resize(task::kActionSize, static_cast<Eigen::Index>(local_envs_) * ppo_cfg_.steps_per_env);
  }
  if (uses_history()) history_ = control::FrameHistory(history_layout_, local_envs_);
  input_rows_ = spec.obs_dim;
  if (opt_.privileged_critic) spec.critic_obs_dim = input_rows_ + task::kPrivilegedSize;
  Rng init = rng_.split(2);
  ac_ = std::make_unique<ActorCritic>(spec, init);
  for (size_t k = 0; trains_experts() && k < opt_.gate_experts.size(); ++k) {
    const std::vector<float>& p = opt_.gate_experts[k].policy->actor_params;
    std::copy(p.begin(), p.end(), ac_->expert(static_cast<int>(k)).params());
  }
  if (comm_->rank() > 0) rng_ = rng_.split(1000 + static_cast<uint64_t>(comm_->rank()));
  ac_->reserve(std::max(local_envs_, local_envs_ * ppo_cfg_.steps_per_env / ppo_cfg_.minibatches));
  int batch = local_envs_ * ppo_cfg_.steps_per_env;
  ppo_ = std::make_unique<Ppo>(ppo_cfg_, *ac_, batch);
  ppo_->set_comm(comm_);
  storage_ = RolloutStorage(ppo_cfg_.steps_per_env, local_envs_, input_rows_, spec.critic_obs_dim, task::kActionSize);
  normalizer_ = nn::RunningNormalizer(task::kObsSize, opt_.normalizer);
  batch_moments_ = nn::RunningNormalizer(task::kObsSize, opt_.normalizer);
  obs_norm_.resize(input_rows_, local_envs_);
  if (opt_.privileged_critic) {
    privileged_normalizer_ = nn::RunningNormalizer(task::kPrivilegedSize, opt_.normalizer);
    privileged_.resize(static_cast<size_t>(local_envs_) * task::kPrivilegedSize);
    critic_norm_.resize(spec.critic_obs_dim, local_envs_);
  }
  last_values_.resize(local_envs_);
  venv_->reset_all();
  record_history(true);
  if (opt_.normalize_obs) update_normalizer();
}

void Trainer::check_experts_fit(const std::vector<control::GateExpert>& experts, const char* flag) const {
  const control::Policy& first = *experts.front().policy;
  if (first.urdf != urdf_xml_) throw BadValue(flag, first.path + " was trained on another robot than --robot");
  if (!task::same_drive(*first.setup.model, *model_))
    throw BadValue(flag, first.path + " was trained with another robot file than --robot (other joints, default "
                                      "pose or fall bodies)");
  if (task::to_map(first.setup.sim).bytes() != task::to_map(sim_cfg_).bytes())
    throw BadValue(flag, first.path + " was trained with other simulator settings than this run's (give its "
                                      "action scales, gains and time steps)");
  if (const std::string d = task::layout_difference(task::observation_layout(task_cfg_),
                                                    task::observation_layout(first.setup.task));
      !d.empty())
    throw BadValue(flag, first.path + " was trained with other observations than this run's: " + d);
}

void Trainer::update_normalizer() {
  nn::ConstMatrixMap obs(venv_->observations(), task::kObsSize, local_envs_);
  if (comm_->size() == 1) {
    normalizer_.update(obs);
    return;
  }
  // Every rank's batch moments, merged in rank order: the same statistics on every rank.
  batch_moments_.clear();
  batch_moments_.update(obs);
  const size_t width = batch_moments_.packed_size();
  packed_.resize(width);
  batch_moments_.pack(packed_.data());
  gathered_.resize(width * static_cast<size_t>(comm_->size()));
  comm_->all_gather(packed_.data(), width, gathered_.data());
  for (int r = 0; r < comm_->size(); ++r) normalizer_.merge_packed(gathered_.data() + width * static_cast<size_t>(r));
}

double Trainer::mean_level() const {
  if (comm_->size() == 1) return venv_->mean_level();
  double sum[2] = {venv_->mean_level() * venv_->size(), static_cast<double>(venv_->size())};
  std::vector<double> scratch;
  comm_->sum_in_rank_order(sum, 2, scratch);
  return sum[0] / sum[1];
}

double Trainer::mean_level_of_grid(int grid) const {
  if (comm_->size() == 1) return venv_->mean_level_of_grid(grid);
  int mine = 0;
  for (int i = grid; i < venv_->size(); i += venv_->grid_count()) ++mine;
  double sum[2] = {venv_->mean_level_of_grid(grid) * mine, static_cast<double>(mine)};
  std::vector<double> scratch;
  comm_->sum_in_rank_order(sum, 2, scratch);
  return sum[1] > 0 ? sum[0] / sum[1] : 0.0;
}

uint64_t Trainer::parameter_hash() const {
  // FNV-1a over the parameters' bytes: equal on every rank exactly when the parameters are.
  uint64_t h = 1469598103934665603ull;
  const auto* b = reinterpret_cast<const unsigned char*>(ac_->params());
  for (size_t i = 0; i < ac_->param_count() * sizeof(float); ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

void Trainer::gather_episodes() {
  if (comm_->size() > 1) {
    // Every rank's finished episodes, in rank order, so the window (and the log) covers all robots.
    std::string mine(reinterpret_cast<const char*>(new_episodes_.data()), new_episodes_.size() * sizeof(EpisodeRecord));
    std::vector<std::string> all = comm_->all_gather_bytes(mine);
    new_episodes_.clear();
    for (const std::string& part : all) {
      const size_t count = part.size() / sizeof(EpisodeRecord);
      for (size_t k = 0; k < count; ++k) {
        EpisodeRecord e;
        std::memcpy(&e, part.data() + k * sizeof(EpisodeRecord), sizeof(EpisodeRecord));
        new_episodes_.push_back(e);
      }
    }
  }
  for (const EpisodeRecord& e : new_episodes_) {
    window_.push_back(e);
    if (static_cast<int>(window_.size()) > opt_.log_window) window_.pop_front();
  }
}

void Trainer::warm_start_gate(const control::Gate& g) {
  nn::Mlp& mine = ac_->actor();
  if (!(g.actor_spec == mine.spec()))
    throw BadValue("hidden", "the initial gate's network (" + describe(g.actor_spec) + ") differs from this run's (" +
                                 describe(mine.spec()) + "): give the same " + BadValue::ref("hidden"));
  std::copy(g.actor_params.begin(), g.actor_params.end(), mine.params());
  for (int k = 0; k < task::kActionSize; ++k) ac_->std()[k] = g.action_std[static_cast<size_t>(k)];
  normalizer_ = g.normalizer;
}

void Trainer::warm_start(const control::Policy& p) {
  if (trains_gate()) throw BadValue("init-policy", "a gate starts fresh over its experts (no --init-policy)");
  if (p.student != opt_.student)
    throw UsageError(p.student ? "the initial policy is a student (it reads a history); train it as one"
                               : "the initial policy reads no history; a student cannot start from it");
  if (p.action_std.size() != static_cast<size_t>(task::kActionSize))
    throw UsageError("the initial policy has " + std::to_string(p.action_std.size()) + " action stds, expected " +
                     std::to_string(task::kActionSize));
  if (p.normalizer.dim() != task::kObsSize) throw UsageError("the initial policy's normaliser is not 52 wide");
  if (p.student) {
    const nn::ConvMlpSpec& mine = ac_->spec().student_spec();
    if (!(p.history == history_layout_) || !(p.student_spec == mine))
      throw BadValue("hidden", "the initial student's history and network differ from this run's: give the same " +
                                   BadValue::ref("hidden"));
    std::copy(p.student_params.begin(), p.student_params.end(), ac_->student().params());
  } else {
    nn::Mlp& mine = ac_->actor();
    const nn::MlpSpec& a = p.actor_spec;
    const nn::MlpSpec& b = mine.spec();
    if (a.inputs != b.inputs || a.outputs != b.outputs || a.hidden != b.hidden || a.activation != b.activation)
      throw BadValue("hidden", "the initial policy's actor (" + describe(a) + ") differs from this run's (" +
                                   describe(b) + "): give the same " + BadValue::ref("hidden"));
    std::copy(p.actor_params.begin(), p.actor_params.end(), mine.params());
  }
  for (int k = 0; k < task::kActionSize; ++k) ac_->std()[k] = p.action_std[static_cast<size_t>(k)];
  normalizer_ = p.normalizer;
}

void Trainer::normalize_into(const float* raw, nn::MatrixMap out) {
  nn::ConstMatrixMap in(raw, task::kObsSize, local_envs_);
  if (opt_.normalize_obs) normalizer_.normalize(in, out);
  else out = in;
}

void Trainer::inputs_into(nn::MatrixMap out) {
  if (!uses_history()) {
    normalize_into(venv_->observations(), out);
    return;
  }
  const int n = local_envs_, rows = history_layout_.rows();
  const nn::RunningNormalizer* norm = opt_.normalize_obs ? &normalizer_ : nullptr;
  for (int i = 0; i < n; ++i) history_.features(i, norm, out.col(i).data());
  if (!trains_gate()) return;
  if (trains_experts()) {
    // The experts' own observations, through their own (frozen) normalisers: their networks run in the actor.
    const nn::ConstMatrixMap raw(venv_->observations(), task::kObsSize, n);
    for (size_t k = 0; k < opt_.gate_experts.size(); ++k) {
      const control::Policy& p = *opt_.gate_experts[k].policy;
      auto block = out.middleRows(rows + static_cast<Eigen::Index>(k) * task::kObsSize, task::kObsSize);
      if (p.normalize_obs) p.normalizer.normalize(raw, block);
      else block = raw;
    }
    return;
  }
  for (size_t k = 0; k < gate_experts_.size(); ++k) {
    gate_experts_[k]->act_batch(venv_->observations(), n, expert_actions_.data());
    out.block(rows + static_cast<Eigen::Index>(k) * task::kActionSize, 0, task::kActionSize, n) =
        nn::ConstMatrixMap(expert_actions_.data(), task::kActionSize, n);
  }
}

void Trainer::critic_inputs_into(const nn::ConstMatrixRef& actor_in, nn::MatrixMap out, bool learn) {
  out.topRows(input_rows_) = actor_in;
  venv_->privileged_into(privileged_.data());
  const nn::ConstMatrixMap raw(privileged_.data(), task::kPrivilegedSize, local_envs_);
  // The critic's own normaliser learns from every collected step, a warm-up's too: it never acts.
  if (opt_.normalize_obs) {
    if (learn) privileged_normalizer_.update(raw);
    auto rows = out.bottomRows(task::kPrivilegedSize);
    privileged_normalizer_.normalize(raw, rows);
  } else {
    out.bottomRows(task::kPrivilegedSize) = raw;
  }
}

void Trainer::label_step(int t) {
  const int n = local_envs_;
  if (opt_.distill_gate) {
    // The gate's soft mix of its experts' means, as moe-run --gate acts.
    const control::Gate& g = *opt_.distill_gate;
    for (int i = 0; i < n; ++i)
      teacher_history_.features(i, g.normalize_obs ? &g.normalizer : nullptr, teacher_features_.col(i).data());
    nn::softmax(teacher_gate_.forward(teacher_features_), teacher_weights_);
    auto target = targets_.middleCols(static_cast<Eigen::Index>(t) * n, n);
    target.setZero();
    for (size_t k = 0; k < teachers_.size(); ++k) {
      teachers_[k]->act_batch(venv_->observations(), n, expert_actions_.data());
      const nn::ConstMatrixMap a(expert_actions_.data(), task::kActionSize, n);
      for (int i = 0; i < n; ++i) target.col(i) += teacher_weights_(static_cast<Eigen::Index>(k), i) * a.col(i);
    }
    return;
  }
  for (int i = 0; i < n; ++i) {
    const terrain::Kind k = venv_->kind_under(i);
    const int idx = terrain::kind_index(k);
    const int teacher = idx < 0 ? -1 : teacher_of_kind_[static_cast<size_t>(idx)];
    if (teacher < 0) throw Error("distillation: robot " + std::to_string(i) + " is on " + terrain::kind_name(k) +
                                 " ground, which no expert teaches");
    kind_under_[static_cast<size_t>(i)] = teacher;
  }
  for (size_t k = 0; k < teachers_.size(); ++k) {
    const int teacher = static_cast<int>(k);
    if (std::find(kind_under_.begin(), kind_under_.end(), teacher) == kind_under_.end()) continue;
    teachers_[k]->act_batch(venv_->observations(), n, expert_actions_.data());
    for (int i = 0; i < n; ++i)
      if (kind_under_[static_cast<size_t>(i)] == teacher)
        targets_.col(static_cast<Eigen::Index>(t) * n + i) =
            nn::ConstVectorMap(expert_actions_.data() + static_cast<size_t>(i) * task::kActionSize, task::kActionSize);
  }
}

void Trainer::label_gate_step(int t) {
  const int n = local_envs_;
  const double after = opt_.gate_label_after;
  for (int i = 0; i < n; ++i) {
    const terrain::Kind under = venv_->kind_under(i);
    const int kind = terrain::kind_index(under);
    int label = kind < 0 ? -1 : labelled_expert_[static_cast<size_t>(kind)];
    // Near the start of a kind's ground a blind gate cannot know it yet: labelled only once well onto it.
    if (label >= 0 && after > 0 && !venv_->onto_kind(i, after)) label = -1;
    gate_labels_[static_cast<size_t>(t) * static_cast<size_t>(n) + static_cast<size_t>(i)] = label;
  }
}

void Trainer::record_history(bool all_start) {
  if (!uses_history()) return;
  const float* obs = venv_->observations();
  for (int i = 0; i < local_envs_; ++i) {
    const float* o = obs + static_cast<size_t>(i) * task::kObsSize;
    const bool start = all_start || venv_->dones()[i];
    if (start) history_.start(i, o);
    else history_.push(i, o);
    if (!opt_.distill_gate) continue;
    if (start) teacher_history_.start(i, o);
    else teacher_history_.push(i, o);
  }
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
  const double t_start = now();
  // Inference batches are small: Eigen's own threads would only wake and wait (and stall under load), so the
  // rollout's products run on one thread; the update's large minibatches use them all.
  const int update_threads = nn::threads();
  nn::set_threads(1);
  std::array<double, task::kTermCount> step_terms{};
  collect(step_terms);
  nn::set_threads(update_threads);
  const double t4 = now();
  const PpoStats stats = update();
  const double t5 = now();
  ++iteration_;
  gather_episodes();
  times_.learning = t5 - t4;
  times_.total = t5 - t_start;
  return iteration_record(stats, step_terms);
}

void Trainer::collect(std::array<double, task::kTermCount>& step_terms) {
  const int n = local_envs_;
  double t_phys = 0, t_inf = 0;
  new_episodes_.clear();
  for (int t = 0; t < ppo_cfg_.steps_per_env; ++t) {
    double t0 = now();
    nn::MatrixMap obs_t = storage_.obs(t);
    inputs_into(obs_t);
    // The critic reads the actor's rows, or those and the privileged values.
    nn::MatrixMap critic_t = opt_.privileged_critic ? storage_.critic_obs(t) : obs_t;
    if (opt_.privileged_critic) critic_inputs_into(obs_t, critic_t, true);
    ac_->act(obs_t, critic_t, rng_, storage_.actions(t), storage_.means(t), storage_.log_probs(t), storage_.values(t));
    storage_.set_stds(t, std::as_const(*ac_).std());
    if (distills()) label_step(t);
    if (!gate_labels_.empty()) label_gate_step(t);
    double t1 = now();
    venv_->step(storage_.actions(t).data());
    record_history(false);
    double t2 = now();
    storage_.rewards(t) = nn::ConstRowVectorMap(venv_->rewards(), n);
    for (int i = 0; i < n; ++i) {
      storage_.dones(t)[i] = venv_->dones()[i];
      storage_.time_outs(t)[i] = venv_->timeouts()[i];
    }
    for (int k = 0; k < task::kTermCount; ++k) step_terms[k] += venv_->term_sums()[k];
    for (const task::Finished& f : venv_->finished())
      new_episodes_.push_back({venv_->grid_of(f.env), f.stats.success, f.stats.reward, static_cast<double>(f.stats.steps),
                               static_cast<double>(f.stats.level), f.stats.terms});
    // During a critic warm-up the policy stays exactly the loaded one: its normaliser included.
    if (opt_.normalize_obs && iteration_ >= opt_.critic_warmup) update_normalizer();
    t_inf += t1 - t0;
    t_phys += t2 - t1;
  }
  double t3 = now();
  inputs_into(nn::MatrixMap(obs_norm_.data(), input_rows_, n));
  if (opt_.privileged_critic)
    critic_inputs_into(obs_norm_, nn::MatrixMap(critic_norm_.data(), critic_norm_.rows(), n), false);
  last_values_ = ac_->evaluate(opt_.privileged_critic ? critic_norm_ : obs_norm_);
  t_inf += now() - t3;
  times_.physics = t_phys;
  times_.inference = t_inf;
}

PpoStats Trainer::update() {
  storage_.compute_returns(nn::ConstRowVectorMap(last_values_.data(), local_envs_), static_cast<float>(ppo_cfg_.gamma),
                           static_cast<float>(ppo_cfg_.lambda));
  // The actor's first update after a critic warm-up starts a fresh Adam: moments that only the critic filled
  // (zero for the actor, with a bias correction long gone) would make its first steps about 3x the learning rate.
  if (opt_.critic_warmup > 0 && iteration_ == opt_.critic_warmup) ppo_->optimizer().reset();
  if (distills() && ppo_cfg_.distill_coef == 0) return ppo_->distill_update(storage_, targets_, rng_);
  return ppo_->update(storage_, rng_, iteration_ >= opt_.critic_warmup, distills() ? &targets_ : nullptr,
                      gate_labels_.empty() ? nullptr : &gate_labels_);
}

io::Map Trainer::iteration_record(const PpoStats& stats, std::array<double, task::kTermCount>& step_terms) {
  const int n = local_envs_;
  int finished = static_cast<int>(new_episodes_.size()), successes = 0;
  for (const EpisodeRecord& e : new_episodes_) successes += e.success;
  long long batch = static_cast<long long>(n) * ppo_cfg_.steps_per_env * comm_->size();
  samples_ += batch;
  std::vector<double> scratch;
  comm_->sum_in_rank_order(step_terms.data(), step_terms.size(), scratch);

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
  if (comm_->size() == 1) {
    rec.put("mean_step_reward", storage_.all_rewards().mean());
  } else {
    double mean_reward = storage_.all_rewards().cast<double>().mean();
    comm_->mean_in_rank_order(&mean_reward, 1, scratch);
    rec.put("mean_step_reward", mean_reward);
  }
  rec.put("success_rate", window_success_rate());
  rec.put("episodes", finished);
  rec.put("iteration_success_rate", finished ? static_cast<double>(successes) / finished : 0.0);
  rec.put("mean_level", mean_level());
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
      levels.put(terrain_labels_[static_cast<size_t>(g)], mean_level_of_grid(g));
      success.put(terrain_labels_[static_cast<size_t>(g)], count > 0 ? wins / count : 0.0);
    }
    rec.put("mean_level_by_terrain", levels);
    rec.put("success_rate_by_terrain", success);
  }
  rec.put("mean_episode_length", w_len / wn * sim_cfg_.control_dt());
  rec.put("reward_terms", terms);
  rec.put("step_reward_terms", step_term_means);
  if (stats.ppo) {  // a distillation update computes none of these
    rec.put("value_loss", stats.value_loss);
    rec.put("surrogate_loss", stats.surrogate_loss);
    rec.put("entropy", stats.entropy);
    rec.put("kl", stats.kl);
    rec.put("clip_fraction", stats.clip_fraction);
  }
  if (stats.distilled) rec.put("distill_loss", stats.distill_loss);
  rec.put("grad_norm", stats.grad_norm);
  rec.put("learning_rate", stats.learning_rate);
  rec.put("action_std", std_mean);
  if (trains_gate()) rec.put("gate_entropy", stats.gate_entropy);
  if (stats.labelled) {
    // The term's loss, and the share of the iteration's samples it taught (on a labelled kind).
    const auto taught = std::count_if(gate_labels_.begin(), gate_labels_.end(), [](int32_t l) { return l >= 0; });
    rec.put("gate_label_loss", stats.gate_label_loss);
    rec.put("gate_labelled", static_cast<double>(taught) / static_cast<double>(gate_labels_.size()));
  }
  rec.put("samples_per_second", static_cast<double>(batch) / times_.total);
  rec.put("time_physics", times_.physics);
  rec.put("time_inference", times_.inference);
  rec.put("time_learning", times_.learning);
  rec.put("time_total", times_.total);
  if (comm_->size() > 1) {
    // Data-parallel: every rank's parameter hash (they must agree) and the time spent in collectives.
    std::vector<uint64_t> hashes(static_cast<size_t>(comm_->size()));
    const uint64_t mine = parameter_hash();
    comm_->all_gather(&mine, 1, hashes.data());
    std::vector<std::string> hex;
    for (uint64_t h : hashes) {
      char buf[17];
      std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
      hex.emplace_back(buf);
      if (h != hashes[0]) throw Error("data-parallel training: the processes' parameters differ after iteration " +
                                      std::to_string(iteration_));
    }
    rec.put("processes", comm_->size());
    rec.put("param_hashes", hex);
    rec.put("time_communication", comm_->seconds() - comm_seconds_);
    comm_seconds_ = comm_->seconds();
  }
  return rec;
}

io::Map Trainer::policy_map() const {
  io::Map training;
  training.put("terrain", terrain_label_);
  if (terrain_labels_.size() > 1) training.put("terrains", terrain_labels_);
  training.put("iterations", iteration_);
  training.put("samples", samples_);
  training.put("seed", opt_.seed);
  training.put("success_rate", window_success_rate());
  training.put("mean_level", mean_level());
  if (opt_.privileged_critic) training.put("privileged_critic", true);
  if (distills()) {
    std::vector<std::string> teachers;
    if (opt_.distill_gate) teachers.push_back("gate=" + opt_.distill_gate->path);
    for (const control::GateExpert& e : opt_.distill_experts) teachers.push_back(terrain::kind_name(e.kind) + "=" + e.source);
    training.put("distilled_from", teachers);
  }
  std::vector<float> stdv(ac_->std().data(), ac_->std().data() + task::kActionSize);
  if (trains_gate()) {
    std::vector<control::GateExpert> experts = opt_.gate_experts;
    if (trains_experts()) {
      io::Map how;
      how.put("under_gate", terrain_label_).put("iterations", iteration_).put("seed", opt_.seed);
      how.put("expert_lr_scale", ppo_cfg_.expert_lr_scale);
      for (size_t k = 0; k < experts.size(); ++k)
        experts[k].bytes = control::fine_tuned_expert_bytes(experts[k], ac_->expert(static_cast<int>(k)), how);
    }
    io::Map m = control::gate_map(gate_layout_, experts, opt_.normalize_obs, normalizer_, ac_->actor(), stdv, training);
    control::put_setup(m, model_->name, urdf_xml_, sim_cfg_, task_cfg_, robot_file_text());
    return m;
  }
  return control::policy_map(model_->name, urdf_xml_, sim_cfg_, task_cfg_, opt_.normalize_obs, normalizer_,
                             ac_->actor(), stdv, training, opt_.student ? &ac_->student() : nullptr, history_layout_,
                             robot_file_text());
}

std::string Trainer::robot_file_text() const { return model_->spec ? model_->spec->text : std::string(); }

}  // namespace wh::rl
