// Softmax over columns and its weighted cross-entropy, with the gradient.
#include "nn/softmax.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace wh::nn {

void softmax(const ConstMatrixRef& logits, Eigen::Ref<Matrix> probs) {
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    const float top = logits.col(j).maxCoeff();
    probs.col(j) = (logits.col(j).array() - top).exp().matrix();
    probs.col(j) /= probs.col(j).sum();
  }
}

double softmax_cross_entropy(const ConstMatrixRef& logits, const int* labels, const float* class_weight,
                             Eigen::Ref<Matrix> grad) {
  const Eigen::Index classes = logits.rows();
  double loss = 0, total = 0;
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    const int y = labels[j];
    if (y < 0 || y >= classes)
      throw Error("softmax cross-entropy: label " + std::to_string(y) + " outside 0.." + std::to_string(classes - 1));
    const float top = logits.col(j).maxCoeff();
    grad.col(j) = (logits.col(j).array() - top).exp().matrix();
    const double sum = grad.col(j).sum();
    const double w = class_weight ? class_weight[y] : 1.0;
    // -log p_y = log(sum exp(z - top)) - (z_y - top), without forming p_y (which may underflow to 0).
    loss += w * (std::log(sum) - (logits(y, j) - top));
    grad.col(j) *= static_cast<float>(w / sum);
    grad(y, j) -= static_cast<float>(w);
    total += w;
  }
  if (total > 0) grad /= static_cast<float>(total);
  return total > 0 ? loss / total : 0.0;
}

}  // namespace wh::nn
