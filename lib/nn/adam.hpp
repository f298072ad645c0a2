// Adam with PyTorch's semantics (bias-corrected, eps added to the corrected sqrt(v)), and global gradient-norm
// clipping, both over one flat float array.
#pragma once
#include <cstddef>
#include <cstdint>

#include "io/record.hpp"
#include "nn/mlp.hpp"

namespace wh::nn {

struct AdamConfig {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

class Adam {
 public:
  Adam() = default;
  explicit Adam(size_t n, AdamConfig config = {});

  // One step: m = b1 m + (1-b1) g, v = b2 v + (1-b2) g^2, p -= lr/(1-b1^t) * m / (sqrt(v)/sqrt(1-b2^t) + eps).
  void step(float* params, const float* grads, double lr) { step(params, grads, lr, size(), lr); }
  // The same with two learning rates: lr for the parameters before index `split`, lr_after from it on (a gate's
  // experts fine-tuned at a fraction of the gate's rate).
  void step(float* params, const float* grads, double lr, size_t split, double lr_after);
  // Forgets the moments and the step count, as a fresh optimiser of the same size.
  void reset();
  size_t size() const { return static_cast<size_t>(m_.size()); }
  int64_t steps() const { return t_; }
  const Vector& first_moment() const { return m_; }
  const Vector& second_moment() const { return v_; }
  const AdamConfig& config() const { return config_; }

  // The optimiser state (betas, eps, step count, moments as float32 arrays), for checkpoints.
  io::Map to_map() const;
  // Restores a state written by to_map for an array of size(); errors name the record and field.
  void load(const io::Fields& f);

 private:
  AdamConfig config_;
  Vector m_, v_;
  int64_t t_ = 0;
};

// Scales g in place so that its 2-norm is at most max_norm (PyTorch's clip_grad_norm_: factor
// max_norm / (norm + 1e-6) when below 1). Returns the norm before clipping, summed in double in index order.
double clip_grad_norm(float* grads, size_t n, double max_norm);

}  // namespace wh::nn
