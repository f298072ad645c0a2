// The actor-critic: two MLPs and the std vector viewing one parameter array.
#include "rl/actor_critic.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "nn/gate_mix.hpp"
#include "nn/serial.hpp"
#include "rl/gaussian.hpp"

namespace wh::rl {

nn::ConvMlpSpec ActorCriticSpec::student_spec() const {
  nn::ConvMlpSpec s;
  s.frame_rows = encoder_frames > 0 ? obs_dim / encoder_frames : obs_dim;
  s.frames = std::max(1, encoder_frames);
  s.channels = encoder_channels;
  s.kernel = encoder_kernel;
  s.stride = encoder_stride;
  s.hidden = actor_hidden;
  s.outputs = action_dim;
  s.activation = activation;
  return s;
}

int ActorCriticSpec::expert_rows() const {
  if (!trains_experts()) return experts * action_dim;
  int rows = 0;
  for (const nn::MlpSpec& e : expert_nets) rows += e.inputs;
  return rows;
}

size_t ActorCriticSpec::actor_param_count() const {
  return has_encoder() ? student_spec().param_count() : actor_spec().param_count();
}

void ActorCriticSpec::validate(const std::string& context) const {
  if (encoder_frames < 0 || (has_encoder() && (experts > 0 || obs_dim % encoder_frames != 0)))
    throw UsageError(context + ": a student's " + std::to_string(encoder_frames) +
                     " history frames must divide its observation, and a gate has none");
  if (has_encoder()) student_spec().validate(context + ": student");
  else actor_spec().validate(context + ": actor");
  critic_spec().validate(context + ": critic");
  if (critic_obs_dim < 0) throw UsageError(context + ": critic observation size must be 0 (shared) or positive");
  if (!(init_std > 0.f) || !std::isfinite(init_std)) throw UsageError(context + ": init_std must be positive");
  if (experts < 0 || (experts > 0 && actor_inputs() < 1))
    throw UsageError(context + ": a gate over " + std::to_string(experts) + " experts needs observations longer than their " +
                     std::to_string(expert_rows()) + " rows");
  if (trains_experts()) {
    if (static_cast<int>(expert_nets.size()) != experts)
      throw UsageError(context + ": " + std::to_string(expert_nets.size()) + " expert networks for a gate over " +
                       std::to_string(experts) + " experts");
    for (const nn::MlpSpec& e : expert_nets) {
      e.validate(context + ": expert");
      if (e.outputs != action_dim) throw UsageError(context + ": an expert's network must give the " +
                                                    std::to_string(action_dim) + " actions");
    }
  }
}

ActorCritic::ActorCritic(const ActorCriticSpec& spec) : spec_(spec) {
  spec_.validate("actor-critic");
  size_t n = spec_.actor_param_count() + spec_.critic_spec().param_count() + static_cast<size_t>(spec_.action_dim);
  for (const nn::MlpSpec& e : spec_.expert_nets) n += e.param_count();
  params_ = nn::Vector::Zero(static_cast<Eigen::Index>(n));
  grads_ = nn::Vector::Zero(static_cast<Eigen::Index>(n));
  bind();
}

ActorCritic::ActorCritic(const ActorCriticSpec& spec, Rng& rng) : ActorCritic(spec) {
  if (spec_.has_encoder()) student_.init(rng);
  else actor_.init(rng);
  critic_.init(rng);
  std().setConstant(spec_.init_std);
}

void ActorCritic::bind() {
  if (spec_.has_encoder()) student_ = nn::ConvMlp(spec_.student_spec(), params_.data(), grads_.data());
  else actor_ = nn::Mlp(spec_.actor_spec(), params_.data(), grads_.data());
  const size_t c = spec_.actor_param_count();
  critic_ = nn::Mlp(spec_.critic_spec(), params_.data() + c, grads_.data() + c);
  experts_.clear();
  size_t at = experts_offset();
  for (const nn::MlpSpec& e : spec_.expert_nets) {
    experts_.emplace_back(e, params_.data() + at, grads_.data() + at);
    at += e.param_count();
  }
}

nn::VectorMap ActorCritic::std() { return nn::VectorMap(params_.data() + std_offset(), spec_.action_dim); }
nn::ConstVectorMap ActorCritic::std() const { return nn::ConstVectorMap(params_.data() + std_offset(), spec_.action_dim); }
nn::VectorMap ActorCritic::std_grad() { return nn::VectorMap(grads_.data() + std_offset(), spec_.action_dim); }

void ActorCritic::copy_params_from(const ActorCritic& other) {
  if (other.params_.size() != params_.size() || !(other.spec_.actor_spec() == spec_.actor_spec()) ||
      other.spec_.has_encoder() != spec_.has_encoder() || !(other.spec_.student_spec() == spec_.student_spec()) ||
      !(other.spec_.critic_spec() == spec_.critic_spec()) || other.spec_.expert_nets != spec_.expert_nets)
    throw Error("actor-critic: cannot copy parameters between networks of different shapes");
  params_ = other.params_;
}

void ActorCritic::reserve(int max_batch) {
  if (spec_.has_encoder()) student_.reserve(max_batch);
  else actor_.reserve(max_batch);
  critic_.reserve(max_batch);
  if (spec_.experts > 0 && weights_.cols() < max_batch) {
    weights_.resize(spec_.experts, max_batch);
    dlogits_.resize(spec_.experts, max_batch);
    mix_.resize(spec_.action_dim, max_batch);
  }
  if (spec_.trains_experts() && expert_means_.cols() < max_batch) {
    for (nn::Mlp& e : experts_) e.reserve(max_batch);
    expert_means_.resize(spec_.experts * spec_.action_dim, max_batch);
    dexpert_.resize(spec_.action_dim, max_batch);
  }
}

nn::ConstMatrixMap ActorCritic::mean_forward(const nn::ConstMatrixRef& obs) {
  if (spec_.has_encoder()) return student_.forward(obs);
  if (spec_.experts == 0) return actor_.forward(obs);
  const Eigen::Index b = obs.cols(), f = spec_.actor_inputs();
  if (obs.rows() != spec_.obs_dim) throw Error("actor-critic: observations of " + std::to_string(obs.rows()) + " rows, expected " + std::to_string(spec_.obs_dim));
  if (b > weights_.cols()) reserve(static_cast<int>(b));
  const nn::ConstMatrixMap logits = actor_.forward(obs.topRows(f));
  if (spec_.trains_experts()) {
    const int a = spec_.action_dim;
    Eigen::Index row = f;
    for (int k = 0; k < spec_.experts; ++k) {
      const Eigen::Index rows = spec_.expert_nets[static_cast<size_t>(k)].inputs;
      expert_means_.block(static_cast<Eigen::Index>(k) * a, 0, a, b) = experts_[static_cast<size_t>(k)].forward(obs.middleRows(row, rows));
      row += rows;
    }
    nn::gate_mix_forward(logits, expert_means_.leftCols(b), weights_.leftCols(b), mix_.leftCols(b));
  } else {
    nn::gate_mix_forward(logits, obs.bottomRows(obs.rows() - f), weights_.leftCols(b), mix_.leftCols(b));
  }
  batch_ = static_cast<int>(b);
  return nn::ConstMatrixMap(mix_.data(), spec_.action_dim, b);
}

void ActorCritic::mean_backward(const nn::ConstMatrixRef& dmean, const nn::ConstMatrixRef& obs, const GateTerms& gate) {
  if (spec_.has_encoder()) {
    student_.backward(obs, dmean);
    return;
  }
  if (spec_.experts == 0) {
    actor_.backward(dmean);
    return;
  }
  const Eigen::Index b = dmean.cols(), f = spec_.actor_inputs();
  if (b != batch_ || obs.cols() != b) throw Error("actor-critic: the gate's backward pass does not follow its forward");
  if (spec_.trains_experts())
    nn::gate_mix_backward(weights_.leftCols(b), expert_means_.leftCols(b), dmean, gate.entropy_coef, dlogits_.leftCols(b));
  else
    nn::gate_mix_backward(weights_.leftCols(b), obs.bottomRows(obs.rows() - f), dmean, gate.entropy_coef,
                          dlogits_.leftCols(b));
  if (gate.labels && gate.label_coef > 0)
    nn::gate_label_backward(weights_.leftCols(b), gate.labels, gate.label_coef, dlogits_.leftCols(b));
  actor_.backward(dlogits_.leftCols(b));
  if (!spec_.trains_experts()) return;
  // Each expert's mean enters the mix with its weight: d(loss)/d(mean_k) = w_k d(loss)/d(mix).
  for (int k = 0; k < spec_.experts; ++k) {
    dexpert_.leftCols(b) = dmean.array().rowwise() * weights_.row(k).leftCols(b).array();
    experts_[static_cast<size_t>(k)].backward(dexpert_.leftCols(b));
  }
}

nn::ConstMatrixMap ActorCritic::gate_weights() const {
  return nn::ConstMatrixMap(weights_.data(), spec_.experts > 0 ? spec_.experts : 0, spec_.experts > 0 ? batch_ : 0);
}

void ActorCritic::act(const nn::ConstMatrixRef& obs, const nn::ConstMatrixRef& critic_obs, Rng& rng,
                      Eigen::Ref<nn::Matrix> actions, Eigen::Ref<nn::Matrix> means, Eigen::Ref<nn::RowVector> log_probs,
                      Eigen::Ref<nn::RowVector> values) {
  const Eigen::Index batch = obs.cols();
  const int d = spec_.action_dim;
  if (critic_obs.cols() != batch || actions.rows() != d || actions.cols() != batch || means.rows() != d ||
      means.cols() != batch || log_probs.cols() != batch || values.cols() != batch)
    throw Error("actor-critic act: output shapes do not match the batch of " + std::to_string(batch));
  means = mean_forward(obs);
  values = critic_.forward(critic_obs);
  const float* sigma = params_.data() + std_offset();
  for (Eigen::Index j = 0; j < batch; ++j) {
    for (int i = 0; i < d; ++i) actions(i, j) = means(i, j) + sigma[i] * static_cast<float>(rng.normal());
    log_probs[j] = gaussian_log_prob(&actions(0, j), &means(0, j), sigma, d);
  }
}

io::Map ActorCritic::to_map() const {
  io::Map m;
  m.put("obs_dim", spec_.obs_dim);
  m.put("critic_obs_dim", spec_.critic_obs_dim);
  m.put("action_dim", spec_.action_dim);
  if (spec_.experts > 0) m.put("experts", spec_.experts);  // absent for plain actors: their checkpoints keep their bytes
  if (spec_.has_encoder()) m.put("encoder", student_.conv_map());
  m.put("actor", actor().to_map());
  m.put("critic", critic_.to_map());
  const float* s = params_.data() + std_offset();
  m.put("std", std::vector<float>(s, s + spec_.action_dim));
  if (spec_.trains_experts()) {
    std::vector<io::Map> nets;
    for (const nn::Mlp& e : experts_) nets.push_back(e.to_map());
    m.put("trained_experts", nets);
  }
  return m;
}

ActorCritic ActorCritic::from_fields(const io::Fields& f) {
  ActorCriticSpec spec;
  spec.obs_dim = nn::read_size(f, "obs_dim", 65536);
  const int64_t cod = f.integer("critic_obs_dim");
  if (cod < 0 || cod > 65536) f.fail("critic_obs_dim", "an integer from 0 (shared) to 65536");
  spec.critic_obs_dim = static_cast<int>(cod);
  spec.action_dim = nn::read_size(f, "action_dim", 65536);
  if (f.has("experts")) spec.experts = nn::read_size(f, "experts", 64);
  std::vector<io::Fields> trained;
  if (f.has("trained_experts")) {
    trained = f.maps("trained_experts");
    if (static_cast<int>(trained.size()) != spec.experts) f.fail("trained_experts", "one network for each of the experts");
    for (const io::Fields& e : trained) spec.expert_nets.push_back(nn::Mlp::spec_from_fields(e));
  }
  const io::Fields af = f.map("actor");
  const io::Fields cf = f.map("critic");
  const nn::MlpSpec as = nn::Mlp::spec_from_fields(af);
  const nn::MlpSpec cs = nn::Mlp::spec_from_fields(cf);
  if (f.has("encoder")) {
    if (spec.experts > 0) f.fail("encoder", "no encoder in a gate");
    const nn::ConvMlpSpec ss = nn::ConvMlp::spec_from_fields(f.map("encoder"), af);
    if (ss.inputs() != spec.obs_dim || ss.outputs != spec.action_dim)
      f.fail("encoder", "frames of obs_dim / frames rows each and action_dim outputs");
    spec.encoder_frames = ss.frames;
    spec.encoder_channels = ss.channels;
    spec.encoder_kernel = ss.kernel;
    spec.encoder_stride = ss.stride;
  } else if (as.inputs != spec.actor_inputs() || as.outputs != (spec.experts > 0 ? spec.experts : spec.action_dim)) {
    af.fail("inputs", "obs_dim inputs (less the experts' means) and action_dim outputs (a gate: one per expert)");
  }
  if (cs.inputs != spec.critic_inputs() || cs.outputs != 1) cf.fail("inputs", "the critic's observation size and 1 output");
  if (cs.activation != as.activation) cf.fail("activation", "the actor's activation");
  spec.actor_hidden = as.hidden;
  spec.critic_hidden = cs.hidden;
  spec.activation = as.activation;
  ActorCritic ac(spec);
  if (spec.has_encoder()) ac.student_.load(f.map("encoder"), af);
  else ac.actor_.load(af);
  ac.critic_.load(cf);
  for (size_t k = 0; k < trained.size(); ++k) ac.experts_[k].load(trained[k]);
  nn::read_floats_into(f, "std", ac.params_.data() + ac.std_offset(), static_cast<size_t>(spec.action_dim));
  for (int i = 0; i < spec.action_dim; ++i)
    if (!(ac.std()[i] > 0.f)) f.fail("std", "positive standard deviations");
  return ac;
}

}  // namespace wh::rl
