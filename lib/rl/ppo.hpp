// rsl_rl v1.0.2's PPO update: E epochs over the same M shuffled minibatches, clipped surrogate, clipped value loss,
// entropy bonus, one Adam over [actor | critic | std] with global gradient-norm clipping, and the adaptive learning
// rate on the Gaussian KL, checked on every minibatch before its step.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/comm.hpp"
#include "core/rng.hpp"
#include "io/record.hpp"
#include "nn/adam.hpp"
#include "rl/actor_critic.hpp"
#include "rl/storage.hpp"

namespace wh::rl {

// rsl_rl / legged_gym defaults.
struct PpoConfig {
  int steps_per_env = 24;          // rollout length per environment and iteration
  int epochs = 5;
  int minibatches = 4;
  double gamma = 0.99;
  double lambda = 0.95;
  double clip = 0.2;               // ratio clip, and the value clip
  double value_coef = 1.0;
  bool clipped_value_loss = true;
  double entropy_coef = 0.01;
  double learning_rate = 1e-3;     // initial; adapted when adaptive_lr
  bool adaptive_lr = true;         // rsl_rl's schedule "adaptive"
  double desired_kl = 0.01;
  double lr_min = 1e-5;
  double lr_max = 1e-2;
  double lr_factor = 1.5;
  double max_grad_norm = 1.0;
  double min_std = 1e-6;           // floor on the std after each step: keeps log(std) finite (not in rsl_rl)
  double gate_entropy_coef = 0;    // a soft gate's bonus on its weights' entropy (against collapse onto one expert)
  double expert_lr_scale = 0;      // a gate's experts trained with it at this fraction of its learning rate (0: frozen)
  // With a teacher: PPO's loss plus this times the distillation loss, which holds the student near what it was
  // taught while PPO improves it (0: the distillation loss alone, no PPO).
  double distill_coef = 0;
  // A soft gate taught, beside PPO, which expert to weigh where a label says (the kind under each robot, on the kinds
  // the trainer labels): this times the mean cross-entropy of its weights against the labels (0: no labels).
  double gate_label_coef = 0;

  // Throws wh::UsageError naming `context` and the setting for an out-of-range value.
  void validate(const std::string& context) const;
  io::Map to_map() const;
};

// One loss term and its derivative with respect to its argument (ratio or value). Where torch.max ties, the
// gradient is split evenly between the branches, and clamp passes gradient on its closed interval, as in PyTorch.
struct LossTerm {
  float loss = 0.f;
  float grad = 0.f;
};
// max(-A r, -A clip(r, 1 - c, 1 + c)).
LossTerm surrogate_term(float ratio, float advantage, float clip);
// max((V - R)^2, (V_old + clip(V - V_old, -c, c) - R)^2), or (R - V)^2 when not clipped.
LossTerm value_term(float value, float old_value, float ret, float clip, bool clipped);
// rsl_rl's rule: lr / factor (not below lr_min) when kl > 2 desired; lr * factor (not above lr_max) when
// 0 < kl < desired / 2; otherwise unchanged.
double adapt_learning_rate(double lr, double kl, const PpoConfig& config);

// Means over one minibatch.
struct LossStats {
  double surrogate = 0;      // mean clipped surrogate
  double value = 0;          // mean (clipped) value loss
  double entropy = 0;        // mean entropy
  double kl = 0;             // mean KL(old || current)
  double clip_fraction = 0;  // share of samples with |ratio - 1| > clip
  double gate_entropy = 0;   // a soft gate's mean weight entropy, nats (0 without one)
  double distill = 0;        // mean squared error of the action means to the teacher's (0 without targets)
  double gate_label = 0;     // a gate's mean cross-entropy against its labels (0 without them)
};

// Means over all minibatch updates of one PPO update.
struct PpoStats {
  double surrogate_loss = 0, value_loss = 0, entropy = 0, kl = 0, clip_fraction = 0;
  double gate_entropy = 0;   // a soft gate's mean weight entropy (logged only for gates)
  bool gate = false;
  double distill_loss = 0;   // the mean squared error of the action means to the teacher's targets
  bool distilled = false;    // distill_loss was computed
  double gate_label_loss = 0;  // a labelled gate's mean cross-entropy against its labels
  bool labelled = false;       // gate_label_loss was computed
  bool ppo = true;           // the PPO terms were computed (not in a distillation update)
  double grad_norm = 0;      // before clipping
  double learning_rate = 0;  // after the update
  int updates = 0;
  io::Map to_map() const;
};

class Ppo {
 public:
  // batch_size: steps_per_env x envs, the storage's size; minibatches of batch_size / minibatches samples.
  Ppo(const PpoConfig& config, ActorCritic& ac, int batch_size);

  const PpoConfig& config() const { return config_; }
  int minibatch_size() const { return minibatch_size_; }
  double learning_rate() const { return lr_; }
  void set_learning_rate(double lr) { lr_ = lr; }
  nn::Adam& optimizer() { return adam_; }
  // Data-parallel training: each minibatch's gradient and loss figures are averaged over the ranks before the
  // step, so every rank takes the same step. Null (the default): this process alone.
  void set_comm(Comm* comm) { comm_ = comm; }

  // The whole update from a storage whose returns are computed. The shuffle draws from rng. With train_actor
  // false only the critic learns (the actor's and std's gradients are zeroed, the learning rate is not adapted):
  // a critic warm-up under a policy loaded from a file. With targets (as for distill_update), the loss gains
  // distill_coef times the distillation loss. With labels (storage.size(), sample t * N + n: the expert a gate should
  // weigh there, or -1) and gate_label_coef, gate_label_coef times the gate's cross-entropy against them.
  PpoStats update(RolloutStorage& storage, Rng& rng, bool train_actor = true, const nn::Matrix* targets = nullptr,
                  const std::vector<int32_t>* labels = nullptr);
  // Distillation instead of PPO (DAgger's supervised step): the same epochs over the same shuffled minibatches,
  // the loss the mean over samples and action dimensions of (mean - target)^2, targets (action_dim x
  // storage.size(), column t * N + n) the teachers' mean actions for the stored observations. Only the actor learns;
  // the learning rate stays as configured.
  PpoStats distill_update(RolloutStorage& storage, const nn::Matrix& targets, Rng& rng);
  // Forward over mb, the loss terms, and the gradient of surrogate + value_coef value - entropy_coef entropy written
  // into the actor-critic's grads(); no step. With targets (action_dim x mb.size(), the teacher's mean actions for
  // mb's samples) the loss gains distill_coef times their mean squared error; with labels (mb.size(), as update's)
  // gate_label_coef times the gate's cross-entropy against them.
  LossStats compute_gradient(const Minibatch& mb, const nn::Matrix* targets = nullptr, const int32_t* labels = nullptr);

  // Learning rate and optimiser state, for checkpoints.
  io::Map state_to_map() const;
  void load_state(const io::Fields& f);

 private:
  // One permutation of the batch for all of an update's epochs (Fisher-Yates from the top, as rsl_rl v1.0.2).
  void shuffle(Rng& rng);
  // Whether gate labels given to an update teach anything: a gate, and a label term in the loss.
  bool labels_teach() const { return config_.gate_label_coef > 0 && ac_.spec().experts > 0; }

  PpoConfig config_;
  ActorCritic& ac_;
  int batch_size_ = 0;
  int minibatch_size_ = 0;
  double lr_ = 0;
  nn::Adam adam_;
  std::vector<int32_t> perm_;
  Minibatch mb_;
  nn::Matrix dmean_, target_mb_;
  std::vector<int32_t> label_mb_;
  nn::RowVector dvalue_;
  Eigen::VectorXd dstd_;
  Comm* comm_ = nullptr;
  std::vector<float> grad_scratch_;
  std::vector<double> stat_scratch_;
  std::vector<LossStats> block_stats_;  // compute_gradient's per-block sums
  Eigen::MatrixXd block_dstd_;
  nn::Vector log_std_, inv_var_;
};

}  // namespace wh::rl
