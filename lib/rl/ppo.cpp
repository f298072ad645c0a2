// The PPO update: gather, forward, per-sample loss gradients, backward, clip, Adam; sums in sample order.
#include "rl/ppo.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.hpp"
#include "nn/gate_mix.hpp"
#include "rl/gaussian.hpp"

namespace wh::rl {

namespace {

// Gradient of torch.maximum(a, b) with respect to its two inputs: split evenly on a tie.
LossTerm max_term(float a, float da, float b, float db) {
  if (a > b) return {a, da};
  if (b > a) return {b, db};
  return {a, 0.5f * (da + db)};
}

}  // namespace

void PpoConfig::validate(const std::string& context) const {
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw UsageError(context + ": " + what);
  };
  need(steps_per_env >= 1, "steps_per_env must be at least 1");
  need(epochs >= 1, "epochs must be at least 1");
  need(minibatches >= 1, "minibatches must be at least 1");
  need(gamma >= 0 && gamma <= 1, "gamma must be in [0, 1]");
  need(lambda >= 0 && lambda <= 1, "lambda must be in [0, 1]");
  need(clip > 0 && clip < 1, "clip must be in (0, 1)");
  need(value_coef >= 0 && std::isfinite(value_coef), "value_coef must be non-negative");
  need(std::isfinite(entropy_coef), "entropy_coef must be finite");
  need(learning_rate > 0 && std::isfinite(learning_rate), "learning_rate must be positive");
  need(desired_kl > 0 && std::isfinite(desired_kl), "desired_kl must be positive");
  need(lr_min > 0 && lr_max >= lr_min && std::isfinite(lr_max), "lr_min and lr_max must satisfy 0 < lr_min <= lr_max");
  need(lr_factor > 1 && std::isfinite(lr_factor), "lr_factor must be above 1");
  need(max_grad_norm > 0 && std::isfinite(max_grad_norm), "max_grad_norm must be positive");
  need(min_std > 0 && min_std < 1, "min_std must be in (0, 1)");
  need(gate_entropy_coef >= 0 && gate_entropy_coef <= 1, "gate_entropy_coef must be in [0, 1]");
  need(expert_lr_scale >= 0 && expert_lr_scale <= 1, "expert_lr_scale must be in [0, 1]");
  need(distill_coef >= 0 && distill_coef <= 100, "distill_coef must be in [0, 100]");
  need(gate_label_coef >= 0 && gate_label_coef <= 100, "gate_label_coef must be in [0, 100]");
}

io::Map PpoConfig::to_map() const {
  io::Map m;
  m.put("steps_per_env", steps_per_env).put("epochs", epochs).put("minibatches", minibatches);
  m.put("gamma", gamma).put("lambda", lambda).put("clip", clip).put("value_coef", value_coef);
  m.put("clipped_value_loss", clipped_value_loss).put("entropy_coef", entropy_coef);
  m.put("learning_rate", learning_rate).put("adaptive_lr", adaptive_lr).put("desired_kl", desired_kl);
  m.put("lr_min", lr_min).put("lr_max", lr_max).put("lr_factor", lr_factor);
  m.put("max_grad_norm", max_grad_norm).put("min_std", min_std);
  if (gate_entropy_coef != 0) m.put("gate_entropy_coef", gate_entropy_coef);  // gates only: other files keep their bytes
  if (expert_lr_scale != 0) m.put("expert_lr_scale", expert_lr_scale);
  if (distill_coef != 0) m.put("distill_coef", distill_coef);  // PPO with a teacher only
  if (gate_label_coef != 0) m.put("gate_label_coef", gate_label_coef);  // labelled gates only
  return m;
}

LossTerm surrogate_term(float ratio, float advantage, float clip) {
  const float lo = 1.f - clip, hi = 1.f + clip;
  const float clipped = std::clamp(ratio, lo, hi);
  const float inside = (ratio >= lo && ratio <= hi) ? 1.f : 0.f;
  return max_term(-advantage * ratio, -advantage, -advantage * clipped, -advantage * inside);
}

LossTerm value_term(float value, float old_value, float ret, float clip, bool clipped) {
  const float du = value - ret;
  if (!clipped) return {du * du, 2.f * du};
  const float change = value - old_value;
  const float vc = old_value + std::clamp(change, -clip, clip);
  const float inside = (change >= -clip && change <= clip) ? 1.f : 0.f;
  const float dc = vc - ret;
  return max_term(du * du, 2.f * du, dc * dc, 2.f * dc * inside);
}

double adapt_learning_rate(double lr, double kl, const PpoConfig& c) {
  if (kl > c.desired_kl * 2.0) return std::max(c.lr_min, lr / c.lr_factor);
  if (kl < c.desired_kl / 2.0 && kl > 0.0) return std::min(c.lr_max, lr * c.lr_factor);
  return lr;
}

io::Map PpoStats::to_map() const {
  io::Map m;
  m.put("surrogate_loss", surrogate_loss).put("value_loss", value_loss).put("entropy", entropy).put("kl", kl);
  m.put("clip_fraction", clip_fraction).put("grad_norm", grad_norm).put("learning_rate", learning_rate);
  m.put("updates", updates);
  if (gate) m.put("gate_entropy", gate_entropy);
  if (distilled) m.put("distill_loss", distill_loss);
  if (labelled) m.put("gate_label_loss", gate_label_loss);
  return m;
}

Ppo::Ppo(const PpoConfig& config, ActorCritic& ac, int batch_size)
    : config_(config), ac_(ac), batch_size_(batch_size), lr_(config.learning_rate), adam_(ac.param_count()) {
  config_.validate("ppo");
  if (batch_size < config_.minibatches)
    throw UsageError("ppo: a batch of " + std::to_string(batch_size) + " samples cannot make " +
                     std::to_string(config_.minibatches) + " minibatches");
  minibatch_size_ = batch_size / config_.minibatches;
  perm_.resize(static_cast<size_t>(minibatch_size_) * static_cast<size_t>(config_.minibatches));
  const ActorCriticSpec& s = ac_.spec();
  mb_.resize(minibatch_size_, s.obs_dim, s.critic_obs_dim, s.action_dim);
  dmean_.resize(s.action_dim, minibatch_size_);
  dvalue_.resize(minibatch_size_);
  dstd_.resize(s.action_dim);
  log_std_.resize(s.action_dim);
  inv_var_.resize(s.action_dim);
  ac_.reserve(minibatch_size_);
}

LossStats Ppo::compute_gradient(const Minibatch& mb, const nn::Matrix* targets, const int32_t* labels) {
  const int m = mb.size();
  const int d = ac_.spec().action_dim;
  if (m < 1 || m > dmean_.cols() || mb.actions.rows() != d)
    throw Error("ppo: minibatch of " + std::to_string(m) + " samples does not fit the update's buffers");
  if (targets && (targets->rows() != d || targets->cols() != m))
    throw Error("ppo: " + std::to_string(targets->cols()) + " teacher targets for a minibatch of " + std::to_string(m));
  const nn::ConstMatrixMap mu = ac_.mean_forward(mb.obs);
  const nn::ConstMatrixMap value = ac_.critic().forward(mb.critic_input());
  const nn::ConstVectorMap sigma = std::as_const(ac_).std();
  for (int i = 0; i < d; ++i) {
    log_std_[i] = std::log(sigma[i]);
    inv_var_[i] = 1.f / (sigma[i] * sigma[i]);
  }
  const float clip = static_cast<float>(config_.clip);
  const float inv_m = 1.f / static_cast<float>(m);
  const float value_scale = static_cast<float>(config_.value_coef) * inv_m;
  const float log_c = static_cast<float>(kLogSqrt2Pi);
  // The per-sample terms over fixed blocks of samples in parallel (their count depends on m alone, and the
  // blocks' sums are added in block order: the same result on any number of cores).
  const int blocks = std::clamp(m / 256, 1, 4);
  block_stats_.assign(static_cast<size_t>(blocks), LossStats{});
  block_dstd_.setZero(d, blocks);
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (int k = 0; k < blocks; ++k) {
    const int j0 = static_cast<int>(static_cast<long long>(m) * k / blocks);
    const int j1 = static_cast<int>(static_cast<long long>(m) * (k + 1) / blocks);
    LossStats& bs = block_stats_[static_cast<size_t>(k)];
    double* bdstd = block_dstd_.col(k).data();
    for (int j = j0; j < j1; ++j) {
      float logp = 0.f;
      for (int i = 0; i < d; ++i) {
        const float diff = mb.actions(i, j) - mu(i, j);
        logp += -(diff * diff) / (2.f * sigma[i] * sigma[i]) - log_std_[i] - log_c;
      }
      const float ratio = std::exp(logp - mb.old_log_probs[j]);
      const LossTerm s = surrogate_term(ratio, mb.advantages[j], clip);
      bs.surrogate += s.loss;
      if (std::fabs(ratio - 1.f) > clip) bs.clip_fraction += 1;
      // d(loss)/d(log p) = d(loss)/d(ratio) * ratio, then through log p to the mean and the std.
      const float g = s.grad * ratio * inv_m;
      for (int i = 0; i < d; ++i) {
        const float diff = mb.actions(i, j) - mu(i, j);
        dmean_(i, j) = g * diff * inv_var_[i];
        bdstd[i] += static_cast<double>(g * (diff * diff * inv_var_[i] - 1.f) / sigma[i]);
      }
      const LossTerm v = value_term(value(0, j), mb.old_values[j], mb.returns[j], clip, config_.clipped_value_loss);
      bs.value += v.loss;
      dvalue_[j] = v.grad * value_scale;
      bs.kl += gaussian_kl(&mb.old_means(0, j), &mb.old_stds(0, j), mu.data() + static_cast<Eigen::Index>(j) * d, sigma.data(), d);
    }
  }
  LossStats st;
  dstd_.setZero();
  for (int k = 0; k < blocks; ++k) {
    const LossStats& bs = block_stats_[static_cast<size_t>(k)];
    st.surrogate += bs.surrogate;
    st.value += bs.value;
    st.kl += bs.kl;
    st.clip_fraction += bs.clip_fraction;
    dstd_ += block_dstd_.col(k);
  }
  st.entropy = gaussian_entropy(sigma.data(), d);
  st.surrogate /= m;
  st.value /= m;
  st.kl /= m;
  st.clip_fraction /= m;
  if (targets) {
    // distill_coef x mean over samples and action dimensions of (mean - target)^2, as distill_update's loss.
    const auto diff = (mu - *targets).eval();
    st.distill = static_cast<double>(diff.squaredNorm()) / (static_cast<double>(m) * d);
    dmean_.leftCols(m) += (static_cast<float>(2.0 * config_.distill_coef / (static_cast<double>(m) * d)) * diff);
  }
  const bool labelled = labels && labels_teach();
  ac_.mean_backward(dmean_.leftCols(m), mb.obs,
                    {config_.gate_entropy_coef, labelled ? labels : nullptr, config_.gate_label_coef});
  if (ac_.spec().experts > 0) st.gate_entropy = nn::gate_entropy(ac_.gate_weights());
  if (labelled) st.gate_label = nn::gate_label_loss(ac_.gate_weights(), labels);
  ac_.critic().backward(dvalue_.leftCols(m));
  nn::VectorMap gstd = ac_.std_grad();
  const double ent = config_.entropy_coef;
  for (int i = 0; i < d; ++i) gstd[i] = static_cast<float>(dstd_[i] - ent / static_cast<double>(sigma[i]));
  return st;
}

void Ppo::shuffle(Rng& rng) {
  const int used = static_cast<int>(perm_.size());
  for (int i = 0; i < used; ++i) perm_[static_cast<size_t>(i)] = i;
  for (int i = used - 1; i > 0; --i) {
    const auto j = static_cast<size_t>(rng.below(static_cast<uint64_t>(i) + 1));
    std::swap(perm_[static_cast<size_t>(i)], perm_[j]);
  }
}

PpoStats Ppo::distill_update(RolloutStorage& storage, const nn::Matrix& targets, Rng& rng) {
  const int d = ac_.spec().action_dim, m = minibatch_size_;
  if (storage.size() != batch_size_ || targets.rows() != d || targets.cols() != batch_size_)
    throw Error("distillation update: " + std::to_string(storage.size()) + " samples and " +
                std::to_string(targets.cols()) + " targets, the update was sized for " + std::to_string(batch_size_));
  shuffle(rng);
  target_mb_.resize(d, m);
  PpoStats out;
  out.distilled = true;
  out.ppo = false;
  const size_t n = ac_.param_count();
  const float scale = 2.f / (static_cast<float>(m) * static_cast<float>(d));
  for (int e = 0; e < config_.epochs; ++e) {
    for (int b = 0; b < config_.minibatches; ++b) {
      const int32_t* idx = perm_.data() + static_cast<size_t>(b) * static_cast<size_t>(m);
      storage.gather(idx, m, mb_);
      for (int j = 0; j < m; ++j) target_mb_.col(j) = targets.col(idx[j]);
      const nn::ConstMatrixMap mu = ac_.mean_forward(mb_.obs);
      dmean_.leftCols(m) = mu - target_mb_;
      const double loss = static_cast<double>(dmean_.leftCols(m).squaredNorm()) / (static_cast<double>(m) * d);
      if (!std::isfinite(loss))
        throw Error("distillation update: non-finite loss at epoch " + std::to_string(e) + ", minibatch " +
                    std::to_string(b) + " (learning rate " + std::to_string(lr_) + ")");
      dmean_.leftCols(m) *= scale;
      ac_.mean_backward(dmean_.leftCols(m), mb_.obs);
      std::fill(ac_.grads() + ac_.critic_offset(), ac_.grads() + n, 0.f);  // the critic and the std stay
      out.grad_norm += nn::clip_grad_norm(ac_.grads(), n, config_.max_grad_norm);
      adam_.step(ac_.params(), ac_.grads(), lr_);
      out.distill_loss += loss;
      ++out.updates;
    }
  }
  out.distill_loss /= out.updates;
  out.grad_norm /= out.updates;
  out.learning_rate = lr_;
  return out;
}

PpoStats Ppo::update(RolloutStorage& storage, Rng& rng, bool train_actor, const nn::Matrix* targets,
                     const std::vector<int32_t>* labels) {
  if (storage.size() != batch_size_)
    throw Error("ppo update: storage holds " + std::to_string(storage.size()) + " samples, the update was sized for " +
                std::to_string(batch_size_));
  if (targets && (targets->rows() != ac_.spec().action_dim || targets->cols() != batch_size_))
    throw Error("ppo update: " + std::to_string(targets->cols()) + " teacher targets, the update was sized for " +
                std::to_string(batch_size_));
  if (targets && comm_ && comm_->size() > 1) throw Error("ppo update: a teacher's targets need one process");
  if (labels && static_cast<int>(labels->size()) != batch_size_)
    throw Error("ppo update: " + std::to_string(labels->size()) + " gate labels, the update was sized for " +
                std::to_string(batch_size_));
  if (!labels_teach()) labels = nullptr;  // nothing to gather
  shuffle(rng);
  PpoStats out;
  out.distilled = targets != nullptr;
  out.labelled = labels != nullptr;
  if (targets) target_mb_.resize(ac_.spec().action_dim, minibatch_size_);
  if (labels) label_mb_.resize(static_cast<size_t>(minibatch_size_));
  const size_t n = ac_.param_count();
  const float min_std = static_cast<float>(config_.min_std);
  for (int e = 0; e < config_.epochs; ++e) {
    for (int b = 0; b < config_.minibatches; ++b) {
      const int32_t* idx = perm_.data() + static_cast<size_t>(b) * static_cast<size_t>(minibatch_size_);
      storage.gather(idx, minibatch_size_, mb_);
      if (targets)
        for (int j = 0; j < minibatch_size_; ++j) target_mb_.col(j) = targets->col(idx[j]);
      if (labels)
        for (int j = 0; j < minibatch_size_; ++j) label_mb_[static_cast<size_t>(j)] = (*labels)[static_cast<size_t>(idx[j])];
      LossStats st = compute_gradient(mb_, targets ? &target_mb_ : nullptr, labels ? label_mb_.data() : nullptr);
      if (comm_ && comm_->size() > 1) {
        comm_->mean_in_rank_order(ac_.grads(), n, grad_scratch_);
        double figures[7] = {st.surrogate, st.value, st.entropy, st.kl, st.clip_fraction, st.gate_entropy, st.gate_label};
        comm_->mean_in_rank_order(figures, 7, stat_scratch_);
        st = {figures[0], figures[1], figures[2], figures[3], figures[4], figures[5], 0.0, figures[6]};
      }
      if (!std::isfinite(st.surrogate) || !std::isfinite(st.value) || !std::isfinite(st.kl))
        throw Error("ppo update: non-finite loss at epoch " + std::to_string(e) + ", minibatch " + std::to_string(b) +
                    " (learning rate " + std::to_string(lr_) + ")");
      if (!train_actor) {
        std::fill(ac_.grads(), ac_.grads() + ac_.critic_offset(), 0.f);
        std::fill(ac_.grads() + ac_.std_offset(), ac_.grads() + n, 0.f);
      } else if (config_.adaptive_lr) {
        lr_ = adapt_learning_rate(lr_, st.kl, config_);
      }
      out.grad_norm += nn::clip_grad_norm(ac_.grads(), n, config_.max_grad_norm);
      adam_.step(ac_.params(), ac_.grads(), lr_, ac_.experts_offset(), lr_ * config_.expert_lr_scale);
      nn::VectorMap sigma = ac_.std();
      sigma = sigma.cwiseMax(min_std);
      out.surrogate_loss += st.surrogate;
      out.value_loss += st.value;
      out.entropy += st.entropy;
      out.kl += st.kl;
      out.clip_fraction += st.clip_fraction;
      out.gate_entropy += st.gate_entropy;
      out.distill_loss += st.distill;
      out.gate_label_loss += st.gate_label;
      ++out.updates;
    }
  }
  const double k = out.updates;
  out.surrogate_loss /= k;
  out.value_loss /= k;
  out.entropy /= k;
  out.kl /= k;
  out.clip_fraction /= k;
  out.gate_entropy /= k;
  out.distill_loss /= k;
  out.gate_label_loss /= k;
  out.gate = ac_.spec().experts > 0;
  out.grad_norm /= k;
  out.learning_rate = lr_;
  return out;
}

io::Map Ppo::state_to_map() const {
  io::Map m;
  m.put("learning_rate", lr_);
  m.put("adam", adam_.to_map());
  return m;
}

void Ppo::load_state(const io::Fields& f) {
  const double lr = f.number("learning_rate");
  if (!(lr > 0)) f.fail("learning_rate", "a positive number");
  adam_.load(f.map("adam"));
  lr_ = lr;
}

}  // namespace wh::rl
