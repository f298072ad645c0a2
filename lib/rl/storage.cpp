// Rollout storage: GAE in float32 as rsl_rl computes it, the normalising moments in double.
#include "rl/storage.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace wh::rl {

void Minibatch::resize(int size, int obs_dim, int critic_obs_dim, int action_dim) {
  obs.resize(obs_dim, size);
  shared_critic_obs = critic_obs_dim <= 0;
  critic_obs.resize(shared_critic_obs ? 0 : critic_obs_dim, shared_critic_obs ? 0 : size);
  actions.resize(action_dim, size);
  old_means.resize(action_dim, size);
  old_stds.resize(action_dim, size);
  old_log_probs.resize(size);
  old_values.resize(size);
  advantages.resize(size);
  returns.resize(size);
}

RolloutStorage::RolloutStorage(int steps, int envs, int obs_dim, int critic_obs_dim, int action_dim)
    : steps_(steps), envs_(envs) {
  if (steps < 1 || envs < 1 || static_cast<int64_t>(steps) * envs > (int64_t(1) << 30))
    throw UsageError("rollout storage: steps and environments must be positive (and their product below 2^30)");
  if (obs_dim < 1 || action_dim < 1 || critic_obs_dim < 0)
    throw UsageError("rollout storage: observation and action sizes must be positive");
  const Eigen::Index n = static_cast<Eigen::Index>(steps) * envs;
  obs_ = nn::Matrix::Zero(obs_dim, n);
  critic_obs_ = nn::Matrix::Zero(critic_obs_dim, critic_obs_dim > 0 ? n : 0);
  actions_ = nn::Matrix::Zero(action_dim, n);
  means_ = nn::Matrix::Zero(action_dim, n);
  stds_ = nn::Matrix::Zero(action_dim, n);
  for (nn::RowVector* v : {&rewards_, &dones_, &time_outs_, &values_, &log_probs_, &returns_, &advantages_})
    *v = nn::RowVector::Zero(n);
  gae_ = nn::RowVector::Zero(envs);
}

void RolloutStorage::set_stds(int t, const nn::ConstVectorMap& std) {
  nn::MatrixMap s = stds(t);
  s.colwise() = std;
}

void RolloutStorage::compute_returns(const nn::ConstRowVectorMap& last_values, float gamma, float lambda) {
  if (last_values.cols() != envs_)
    throw Error("rollout storage: expected " + std::to_string(envs_) + " last values, got " +
                std::to_string(last_values.cols()));
  gae_.setZero();
  for (int t = steps_ - 1; t >= 0; --t) {
    const Eigen::Index base = static_cast<Eigen::Index>(t) * envs_;
    for (int e = 0; e < envs_; ++e) {
      const Eigen::Index i = base + e;
      const float next_value = t == steps_ - 1 ? last_values[e] : values_[i + envs_];
      const float not_done = 1.0f - dones_[i];
      const float reward = rewards_[i] + gamma * values_[i] * time_outs_[i];
      const float delta = reward + not_done * gamma * next_value - values_[i];
      gae_[e] = delta + not_done * gamma * lambda * gae_[e];
      returns_[i] = gae_[e] + values_[i];
    }
  }
  const Eigen::Index n = returns_.size();
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    advantages_[i] = returns_[i] - values_[i];
    sum += advantages_[i];
  }
  const double mean = sum / static_cast<double>(n);
  double sq = 0;
  for (Eigen::Index i = 0; i < n; ++i) sq += (advantages_[i] - mean) * (advantages_[i] - mean);
  const double sd = n > 1 ? std::sqrt(sq / static_cast<double>(n - 1)) : 0.0;
  const float fmean = static_cast<float>(mean);
  const float fsd = static_cast<float>(sd + 1e-8);
  for (Eigen::Index i = 0; i < n; ++i) advantages_[i] = (advantages_[i] - fmean) / fsd;
}

void RolloutStorage::gather(const int32_t* indices, int count, Minibatch& mb) const {
  if (mb.size() != count || mb.obs.rows() != obs_.rows() || mb.actions.rows() != actions_.rows() ||
      mb.shared_critic_obs != (critic_obs_.rows() == 0))
    throw Error("rollout storage: minibatch buffers do not match the storage");
  for (int k = 0; k < count; ++k) {
    const Eigen::Index i = indices[k];
    mb.obs.col(k) = obs_.col(i);
    if (!mb.shared_critic_obs) mb.critic_obs.col(k) = critic_obs_.col(i);
    mb.actions.col(k) = actions_.col(i);
    mb.old_means.col(k) = means_.col(i);
    mb.old_stds.col(k) = stds_.col(i);
    mb.old_log_probs[k] = log_probs_[i];
    mb.old_values[k] = values_[i];
    mb.advantages[k] = advantages_[i];
    mb.returns[k] = returns_[i];
  }
}

}  // namespace wh::rl
