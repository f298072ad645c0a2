// rsl_rl's ActorCritic: a Gaussian actor (MLP mean, a learned state-independent standard deviation, the std itself
// rather than its log) and a separate critic MLP, all parameters in one flat array: [actor | critic | std].
// With experts > 0 the actor is a soft gate: the observation ends with K experts' mean actions (K x action_dim
// rows), the MLP reads the rows before them and gives K logits, and the mean is the softmax-weighted mix of the
// experts' means (nn/gate_mix). With expert_nets the experts are the gate's own to fine-tune: the rows after the
// gate's hold each expert's normalised observation, its network gives its mean, and its parameters follow the std:
// [actor | critic | std | expert 1 | ... | expert K]. With encoder_frames > 0 the actor is a blind student's (nn/conv_mlp): the observation
// is that many frames, the current one first, and a 1-D convolution over them feeds the MLP beside the current frame.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "io/record.hpp"
#include "nn/conv_mlp.hpp"
#include "nn/mlp.hpp"

namespace wh::rl {

struct ActorCriticSpec {
  int obs_dim = 0;
  int critic_obs_dim = 0;  // 0: the critic sees the actor's observations
  int action_dim = 0;
  std::vector<int> actor_hidden{512, 256, 128};
  std::vector<int> critic_hidden{512, 256, 128};
  nn::Activation activation = nn::Activation::elu;
  float init_std = 1.0f;
  int experts = 0;  // a soft gate over this many experts' means (0: a plain Gaussian actor)
  // A gate's experts trained with it, one network each (empty: frozen experts, whose means are in the observation).
  std::vector<nn::MlpSpec> expert_nets;
  int encoder_frames = 0;  // a student's history frames in the observation (0: no convolution)
  int encoder_channels = 16, encoder_kernel = 3, encoder_stride = 2;  // its convolution, in frames

  int critic_inputs() const { return critic_obs_dim > 0 ? critic_obs_dim : obs_dim; }
  bool trains_experts() const { return !expert_nets.empty(); }
  // The rows after the gate's: the frozen experts' means, or the trained experts' observations.
  int expert_rows() const;
  // The rows of the observation the actor's MLP reads: all, or those before the experts' rows.
  int actor_inputs() const { return obs_dim - expert_rows(); }
  nn::MlpSpec actor_spec() const {
    return {actor_inputs(), actor_hidden, experts > 0 ? experts : action_dim, activation};
  }
  nn::MlpSpec critic_spec() const { return {critic_inputs(), critic_hidden, 1, activation}; }
  bool has_encoder() const { return encoder_frames > 0; }
  // The student's network: frames of obs_dim / encoder_frames rows.
  nn::ConvMlpSpec student_spec() const;
  // The actor's parameters: the MLP's, or the student's convolution and head.
  size_t actor_param_count() const;
  // Throws wh::UsageError naming `context` for a bad size or a non-positive init_std.
  void validate(const std::string& context) const;
};

// A gate's own terms in the loss, beside what flows back through its mix.
struct GateTerms {
  double entropy_coef = 0;          // -entropy_coef x the mean entropy of the weights
  const int32_t* labels = nullptr;  // per sample of the batch: the expert it should weigh, or -1 (nn::gate_label_loss)
  double label_coef = 0;            // label_coef x the mean cross-entropy of the weights against the labels
};

class ActorCritic {
 public:
  // Initialises the actor, then the critic, with PyTorch's default Linear init from rng; std = init_std.
  ActorCritic(const ActorCriticSpec& spec, Rng& rng);
  ActorCritic(ActorCritic&&) = default;
  ActorCritic& operator=(ActorCritic&&) = default;
  ActorCritic(const ActorCritic&) = delete;
  ActorCritic& operator=(const ActorCritic&) = delete;

  const ActorCriticSpec& spec() const { return spec_; }
  // The actor's MLP (a student's: the head after its convolution).
  nn::Mlp& actor() { return spec_.has_encoder() ? student_.head() : actor_; }
  nn::Mlp& critic() { return critic_; }
  const nn::Mlp& actor() const { return spec_.has_encoder() ? student_.head() : actor_; }
  // A student's whole actor (valid only with an encoder).
  nn::ConvMlp& student() { return student_; }
  const nn::ConvMlp& student() const { return student_; }
  const nn::Mlp& critic() const { return critic_; }
  nn::VectorMap std();
  nn::ConstVectorMap std() const;
  nn::VectorMap std_grad();

  float* params() { return params_.data(); }
  const float* params() const { return params_.data(); }
  float* grads() { return grads_.data(); }
  size_t param_count() const { return static_cast<size_t>(params_.size()); }
  size_t critic_offset() const { return spec_.actor_param_count(); }
  size_t std_offset() const { return critic_offset() + critic_.param_count(); }
  // Where the trained experts' parameters start (param_count() without them).
  size_t experts_offset() const { return std_offset() + static_cast<size_t>(spec_.action_dim); }
  // A trained expert's network (valid only with expert_nets).
  nn::Mlp& expert(int k) { return experts_[static_cast<size_t>(k)]; }
  const nn::Mlp& expert(int k) const { return experts_[static_cast<size_t>(k)]; }
  // Copies another network's parameters (same spec), e.g. into an inference copy.
  void copy_params_from(const ActorCritic& other);

  // Sizes both networks' work buffers for batches of up to max_batch samples.
  void reserve(int max_batch);

  // A rollout step over B environments: means = actor(obs), actions = means + std * N(0, 1) drawn from rng sample by
  // sample, dimension by dimension; log-probabilities of those actions, values = critic(critic_obs).
  void act(const nn::ConstMatrixRef& obs, const nn::ConstMatrixRef& critic_obs, Rng& rng, Eigen::Ref<nn::Matrix> actions,
           Eigen::Ref<nn::Matrix> means, Eigen::Ref<nn::RowVector> log_probs, Eigen::Ref<nn::RowVector> values);
  // The deterministic policy: action means (action_dim x B), valid until the next actor forward.
  nn::ConstMatrixMap act_inference(const nn::ConstMatrixRef& obs) { return mean_forward(obs); }
  // Action means (action_dim x B) for obs (obs_dim x B): the MLP's output, or the gate's mix of the experts' means.
  nn::ConstMatrixMap mean_forward(const nn::ConstMatrixRef& obs);
  // Back-propagates d(loss)/d(means) through the last mean_forward (on the same obs) into the actor's gradients;
  // a gate adds its terms' gradients to its logits'.
  void mean_backward(const nn::ConstMatrixRef& dmean, const nn::ConstMatrixRef& obs, const GateTerms& gate = {});
  // The gate's weights of the last mean_forward (experts x B); empty without a gate.
  nn::ConstMatrixMap gate_weights() const;
  // Values (1 x B), valid until the next critic forward.
  nn::ConstMatrixMap evaluate(const nn::ConstMatrixRef& critic_obs) { return critic_.forward(critic_obs); }

  // {obs_dim, critic_obs_dim, action_dim, actor: network, critic: network, std: float32 array}; a student adds
  // encoder: its convolution (nn::ConvMlp::conv_map), and actor is its head; a gate that trains its experts adds
  // trained_experts: their networks.
  io::Map to_map() const;
  static ActorCritic from_fields(const io::Fields& f);

 private:
  ActorCritic(const ActorCriticSpec& spec);
  void bind();

  ActorCriticSpec spec_;
  nn::Vector params_, grads_;
  nn::Mlp actor_, critic_;
  nn::ConvMlp student_;  // the actor, with an encoder
  std::vector<nn::Mlp> experts_;       // a gate's trained experts
  nn::Matrix weights_, mix_, dlogits_;  // the gate's work buffers (experts > 0)
  nn::Matrix expert_means_, dexpert_;   // the trained experts' stacked means and one expert's d(loss)/d(mean)
  int batch_ = 0;                       // columns of the last mean_forward
};

}  // namespace wh::rl
