// Softmax and its cross-entropy loss over columns of logits (classes x samples): the classifier's output layer,
// next to the MLP it follows.
#pragma once
#include "nn/mlp.hpp"

namespace wh::nn {

// probs = softmax of each column of logits (max-shifted, so large logits do not overflow); probs may be logits.
void softmax(const ConstMatrixRef& logits, Eigen::Ref<Matrix> probs);
// The weighted mean cross-entropy of softmax(logits) against labels (one class index per column):
// sum_j w_j (-log p_j[label_j]) / sum_j w_j, with w_j = class_weight[label_j] (all 1 when class_weight is null).
// Writes d(loss)/d(logits) into grad (classes x samples), which may not alias logits. Allocation-free.
double softmax_cross_entropy(const ConstMatrixRef& logits, const int* labels, const float* class_weight,
                             Eigen::Ref<Matrix> grad);

}  // namespace wh::nn
