// Adam and gradient clipping: plain loops in index order, so results do not depend on threads or alignment.
#include "nn/adam.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "nn/serial.hpp"

namespace wh::nn {

Adam::Adam(size_t n, AdamConfig config) : config_(config) {
  m_ = Vector::Zero(static_cast<Eigen::Index>(n));
  v_ = Vector::Zero(static_cast<Eigen::Index>(n));
}

void Adam::reset() {
  m_.setZero();
  v_.setZero();
  t_ = 0;
}

void Adam::step(float* params, const float* grads, double lr, size_t split, double lr_after) {
  ++t_;
  // The scalars are formed in double and rounded once, as PyTorch passes Python floats to float32 kernels.
  const float b1 = static_cast<float>(config_.beta1);
  const float b2 = static_cast<float>(config_.beta2);
  const float one_minus_b1 = static_cast<float>(1.0 - config_.beta1);
  const float one_minus_b2 = static_cast<float>(1.0 - config_.beta2);
  const double bc1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
  const float bc2_sqrt = static_cast<float>(std::sqrt(bc2));
  const float eps = static_cast<float>(config_.eps);
  float* m = m_.data();
  float* v = v_.data();
  auto update = [&](Eigen::Index begin, Eigen::Index end, float step_size) {
    for (Eigen::Index i = begin; i < end; ++i) {
      const float g = grads[i];
      m[i] = m[i] * b1 + g * one_minus_b1;
      v[i] = v[i] * b2 + g * g * one_minus_b2;
      const float denom = std::sqrt(v[i]) / bc2_sqrt + eps;
      params[i] -= step_size * (m[i] / denom);
    }
  };
  const Eigen::Index n = m_.size(), split_at = std::min(static_cast<Eigen::Index>(split), n);
  update(0, split_at, static_cast<float>(lr / bc1));
  update(split_at, n, static_cast<float>(lr_after / bc1));
}

io::Map Adam::to_map() const {
  io::Map r;
  r.put("beta1", config_.beta1);
  r.put("beta2", config_.beta2);
  r.put("eps", config_.eps);
  r.put("steps", t_);
  r.put("m", std::vector<float>(m_.data(), m_.data() + m_.size()));
  r.put("v", std::vector<float>(v_.data(), v_.data() + v_.size()));
  return r;
}

void Adam::load(const io::Fields& f) {
  AdamConfig c;
  c.beta1 = f.number("beta1");
  c.beta2 = f.number("beta2");
  c.eps = f.number("eps");
  if (!(c.beta1 >= 0 && c.beta1 < 1)) f.fail("beta1", "a number in [0, 1)");
  if (!(c.beta2 >= 0 && c.beta2 < 1)) f.fail("beta2", "a number in [0, 1)");
  if (!(c.eps > 0)) f.fail("eps", "a positive number");
  const int64_t t = f.integer("steps");
  if (t < 0) f.fail("steps", "a non-negative integer");
  Vector m(m_.size()), v(v_.size());
  read_floats_into(f, "m", m.data(), size());
  read_floats_into(f, "v", v.data(), size());
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (v[i] < 0) f.fail("v", "non-negative second moments");
  config_ = c;
  t_ = t;
  m_ = m;
  v_ = v;
}

double clip_grad_norm(float* grads, size_t n, double max_norm) {
  double sq = 0;
  for (size_t i = 0; i < n; ++i) sq += static_cast<double>(grads[i]) * static_cast<double>(grads[i]);
  const double norm = std::sqrt(sq);
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1.0) {
    const float c = static_cast<float>(coef);
    for (size_t i = 0; i < n; ++i) grads[i] *= c;
  }
  return norm;
}

}  // namespace wh::nn
