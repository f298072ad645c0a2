// The soft gate's output layer: softmax weights over K experts from the gate's logits, and the action as the
// weighted mix of the experts' mean actions (MoE-Loco's soft mixture), with its backward pass and the weights'
// entropy (a bonus on it keeps the gate from collapsing onto one expert early).
#pragma once
#include <cstdint>

#include "nn/mlp.hpp"

namespace wh::nn {

// weights = softmax(logits) (K x B); mix (A x B) = sum_k weights(k, j) * expert_means(k A .. k A + A - 1, j), where
// expert_means holds the K experts' A-dimensional means stacked (K A x B). Allocation-free.
void gate_mix_forward(const ConstMatrixRef& logits, const ConstMatrixRef& expert_means, Eigen::Ref<Matrix> weights,
                      Eigen::Ref<Matrix> mix);
// d(loss)/d(logits) (K x B) from d(loss)/d(mix) (A x B) through the last forward's weights, plus
// -entropy_coef d(mean entropy of the weights)/d(logits) over the B samples (0: none). Allocation-free.
void gate_mix_backward(const ConstMatrixRef& weights, const ConstMatrixRef& expert_means, const ConstMatrixRef& dmix,
                       double entropy_coef, Eigen::Ref<Matrix> dlogits);
// The mean over samples of the weights' entropy, nats.
double gate_entropy(const ConstMatrixRef& weights);
// The supervised term on a gate's weights: the mean over the B samples of -log weights(labels[j], j), where a
// label of -1 marks a sample that adds nothing (it still counts in B). Throws wh::Error for a label outside -1..K-1.
double gate_label_loss(const ConstMatrixRef& weights, const int32_t* labels);
// Adds coef x d(gate_label_loss)/d(logits) to dlogits (K x B): coef / B (weights - onehot(label)) on each labelled
// sample. Allocation-free; throws as gate_label_loss.
void gate_label_backward(const ConstMatrixRef& weights, const int32_t* labels, double coef, Eigen::Ref<Matrix> dlogits);

}  // namespace wh::nn
