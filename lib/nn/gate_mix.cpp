// The soft gate's output layer: softmax weights, the experts' mix, its backward pass and the weights' entropy.
#include "nn/gate_mix.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "nn/softmax.hpp"

namespace wh::nn {

namespace {
void check_shapes(Eigen::Index k, Eigen::Index b, const ConstMatrixRef& expert_means, Eigen::Index a_rows,
                  Eigen::Index a_cols, const char* what) {
  if (k < 1 || expert_means.rows() % k != 0 || expert_means.cols() != b || a_rows * k != expert_means.rows() ||
      a_cols != b)
    throw Error(std::string("gate mix ") + what + ": shapes do not match (" + std::to_string(k) + " experts, " +
                std::to_string(expert_means.rows()) + " stacked mean rows, " + std::to_string(b) + " samples)");
}
// A sample's label: its expert's row, or -1 for none.
int checked_label(const int32_t* labels, Eigen::Index j, Eigen::Index k) {
  const int32_t l = labels[j];
  if (l < -1 || l >= k)
    throw Error("gate label of sample " + std::to_string(j) + " is " + std::to_string(l) + ": expected -1 (none) to " +
                std::to_string(k - 1));
  return l;
}
}  // namespace

void gate_mix_forward(const ConstMatrixRef& logits, const ConstMatrixRef& expert_means, Eigen::Ref<Matrix> weights,
                      Eigen::Ref<Matrix> mix) {
  const Eigen::Index k = logits.rows(), b = logits.cols(), a = mix.rows();
  check_shapes(k, b, expert_means, a, mix.cols(), "forward");
  softmax(logits, weights);
  for (Eigen::Index j = 0; j < b; ++j) {
    mix.col(j).setZero();
    for (Eigen::Index e = 0; e < k; ++e) mix.col(j) += weights(e, j) * expert_means.col(j).segment(e * a, a);
  }
}

void gate_mix_backward(const ConstMatrixRef& weights, const ConstMatrixRef& expert_means, const ConstMatrixRef& dmix,
                       double entropy_coef, Eigen::Ref<Matrix> dlogits) {
  const Eigen::Index k = weights.rows(), b = weights.cols(), a = dmix.rows();
  check_shapes(k, b, expert_means, a, dmix.cols(), "backward");
  const float ent = static_cast<float>(entropy_coef / static_cast<double>(b));
  for (Eigen::Index j = 0; j < b; ++j) {
    // dL/dw_e = dmix . m_e; through the softmax: dL/dz_e = w_e (dL/dw_e - sum_f w_f dL/dw_f).
    // The entropy H = -sum w log w has dH/dz_e = -w_e (log w_e + H); the loss carries -coef H / B.
    float dot = 0.f, h = 0.f;
    for (Eigen::Index e = 0; e < k; ++e) {
      const float w = weights(e, j);
      const float g = dmix.col(j).dot(expert_means.col(j).segment(e * a, a));
      dlogits(e, j) = g;
      dot += w * g;
      if (w > 0.f) h -= w * std::log(w);
    }
    for (Eigen::Index e = 0; e < k; ++e) {
      const float w = weights(e, j);
      const float logw = w > 0.f ? std::log(w) : 0.f;
      dlogits(e, j) = w * (dlogits(e, j) - dot) + ent * w * (logw + h);
    }
  }
}

double gate_entropy(const ConstMatrixRef& weights) {
  if (weights.cols() == 0) return 0.0;
  double total = 0;
  for (Eigen::Index j = 0; j < weights.cols(); ++j)
    for (Eigen::Index e = 0; e < weights.rows(); ++e) {
      const double w = weights(e, j);
      if (w > 0) total -= w * std::log(w);
    }
  return total / static_cast<double>(weights.cols());
}

double gate_label_loss(const ConstMatrixRef& weights, const int32_t* labels) {
  const Eigen::Index k = weights.rows(), b = weights.cols();
  if (b == 0) return 0.0;
  double total = 0;
  for (Eigen::Index j = 0; j < b; ++j) {
    const int l = checked_label(labels, j, k);
    // A weight that underflowed to 0 costs as much as the smallest positive float's: finite, and still the worst.
    if (l >= 0) total -= std::log(std::max(static_cast<double>(weights(l, j)), 1e-38));
  }
  return total / static_cast<double>(b);
}

void gate_label_backward(const ConstMatrixRef& weights, const int32_t* labels, double coef, Eigen::Ref<Matrix> dlogits) {
  const Eigen::Index k = weights.rows(), b = weights.cols();
  if (dlogits.rows() != k || dlogits.cols() != b)
    throw Error("gate label backward: " + std::to_string(dlogits.rows()) + " x " + std::to_string(dlogits.cols()) +
                " gradients for " + std::to_string(k) + " x " + std::to_string(b) + " weights");
  if (b == 0 || coef == 0) return;
  const float c = static_cast<float>(coef / static_cast<double>(b));
  for (Eigen::Index j = 0; j < b; ++j) {
    const int l = checked_label(labels, j, k);
    if (l < 0) continue;
    // d(-log softmax(z)_l)/dz_e = w_e - [e == l].
    for (Eigen::Index e = 0; e < k; ++e) dlogits(e, j) += c * (weights(e, j) - (e == l ? 1.f : 0.f));
  }
}

}  // namespace wh::nn
