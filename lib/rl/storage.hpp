// Rollout storage for T steps x N environments, preallocated, one column per sample at index t * N + n; GAE with
// rsl_rl's time-out bootstrap, advantage normalisation, and minibatch gathering.
#pragma once
#include <cstdint>

#include "nn/mlp.hpp"
#include "rl/actor_critic.hpp"

namespace wh::rl {

// One minibatch, one column per sample.
struct Minibatch {
  nn::Matrix obs, critic_obs, actions, old_means, old_stds;
  nn::RowVector old_log_probs, old_values, advantages, returns;
  bool shared_critic_obs = true;  // critic_obs unused: the critic reads obs

  // Sizes every field for `size` samples (critic_obs only when critic_obs_dim > 0).
  void resize(int size, int obs_dim, int critic_obs_dim, int action_dim);
  int size() const { return static_cast<int>(obs.cols()); }
  const nn::Matrix& critic_input() const { return shared_critic_obs ? obs : critic_obs; }
};

class RolloutStorage {
 public:
  RolloutStorage() = default;
  // critic_obs_dim 0: no separate critic observations.
  RolloutStorage(int steps, int envs, int obs_dim, int critic_obs_dim, int action_dim);

  int steps() const { return steps_; }
  int envs() const { return envs_; }
  int size() const { return steps_ * envs_; }
  int obs_dim() const { return static_cast<int>(obs_.rows()); }
  int critic_obs_dim() const { return static_cast<int>(critic_obs_.rows()); }
  int action_dim() const { return static_cast<int>(actions_.rows()); }

  // Step t's N columns, written by the trainer in place. dones: 1 for every reset (time-outs included, as rsl_rl);
  // time_outs: 1 where the reset was a time-out, whose reward is bootstrapped with gamma * V(s_t).
  nn::MatrixMap obs(int t) { return cols(obs_, t); }
  nn::MatrixMap critic_obs(int t) { return cols(critic_obs_, t); }
  nn::MatrixMap actions(int t) { return cols(actions_, t); }
  nn::MatrixMap means(int t) { return cols(means_, t); }
  nn::MatrixMap stds(int t) { return cols(stds_, t); }
  nn::RowVectorMap rewards(int t) { return seg(rewards_, t); }
  nn::RowVectorMap dones(int t) { return seg(dones_, t); }
  nn::RowVectorMap time_outs(int t) { return seg(time_outs_, t); }
  nn::RowVectorMap values(int t) { return seg(values_, t); }
  nn::RowVectorMap log_probs(int t) { return seg(log_probs_, t); }
  // Step t's std columns set to the policy's current std (it is state-independent).
  void set_stds(int t, const nn::ConstVectorMap& std);

  // Whole-rollout arrays (one column per sample).
  const nn::Matrix& all_obs() const { return obs_; }
  const nn::RowVector& all_rewards() const { return rewards_; }
  const nn::RowVector& all_values() const { return values_; }
  const nn::RowVector& returns() const { return returns_; }
  const nn::RowVector& advantages() const { return advantages_; }

  // GAE backwards over the steps, with r += gamma V(s) on time-outs (rewards themselves are left as stored);
  // returns R = A + V, then advantages normalised once over the batch: (A - mean) / (std + 1e-8), std unbiased.
  void compute_returns(const nn::ConstRowVectorMap& last_values, float gamma, float lambda);
  // Copies the samples at indices[0..count) into mb (sized beforehand to count).
  void gather(const int32_t* indices, int count, Minibatch& mb) const;

 private:
  nn::MatrixMap cols(nn::Matrix& m, int t) {
    return nn::MatrixMap(m.data() + static_cast<Eigen::Index>(t) * envs_ * m.rows(), m.rows(), envs_);
  }
  nn::RowVectorMap seg(nn::RowVector& v, int t) {
    return nn::RowVectorMap(v.data() + static_cast<Eigen::Index>(t) * envs_, envs_);
  }

  int steps_ = 0, envs_ = 0;
  nn::Matrix obs_, critic_obs_, actions_, means_, stds_;
  nn::RowVector rewards_, dones_, time_outs_, values_, log_probs_, returns_, advantages_;
  nn::RowVector gae_;  // per-environment running advantage
};

}  // namespace wh::rl
