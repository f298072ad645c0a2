// The gate as a controller: its network weighs the experts every step (optionally the top k of them).
#include "moe/gate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "nn/softmax.hpp"
#include "task/observation.hpp"

namespace wh::moe {

GateController::GateController(std::shared_ptr<const control::Gate> gate, GateOptions o)
    : Controller(gate->setup), gate_(std::move(gate)), o_(o), history_(gate_->layout.history(), 1), net_(gate_->actor_spec) {
  const int k = gate_->layout.experts;
  if (o_.top_k < 0 || o_.top_k > k)
    throw BadValue("top-k", std::to_string(o_.top_k), "expected 0 (every expert) to the gate's " + std::to_string(k) + " experts");
  for (const control::GateExpert& e : gate_->experts) experts_.push_back(std::make_unique<control::PolicyController>(e.policy));
  std::memcpy(net_.params(), gate_->actor_params.data(), gate_->actor_params.size() * sizeof(float));
  net_.reserve(1);
  features_.resize(gate_->layout.feature_rows());
  weights_.resize(k, 1);
  means_.resize(static_cast<size_t>(k) * task::kActionSize);
  weight_sums_.assign(static_cast<size_t>(k), 0.0);
}

std::unique_ptr<control::Controller> GateController::clone() const {
  return std::make_unique<GateController>(gate_, o_);
}

io::Map GateController::describe() const {
  io::Map m;
  m.put("kind", "gate").put("path", gate_->path).put("layout", gate_->layout.to_map()).put("top_k", o_.top_k);
  std::vector<std::string> kinds, sources;
  for (const control::GateExpert& e : gate_->experts) {
    kinds.push_back(terrain::kind_name(e.kind));
    sources.push_back(e.source);
  }
  m.put("experts", kinds).put("expert_sources", sources).put("actor_hidden", gate_->actor_spec.hidden);
  return m;
}

void GateController::reset() {
  std::fill(weight_sums_.begin(), weight_sums_.end(), 0.0);
  entropy_sum_ = 0;
  steps_ = 0;
}

void GateController::act(const float* obs, double, float* action) {
  if (steps_ == 0) history_.start(0, obs);
  else history_.push(0, obs);
  history_.features(0, gate_->normalize_obs ? &gate_->normalizer : nullptr, features_.data());
  const nn::ConstMatrixMap logits = net_.forward(nn::ConstMatrixMap(features_.data(), features_.size(), 1));
  nn::softmax(logits, weights_);
  const int k = gate_->layout.experts;
  if (o_.top_k > 0 && o_.top_k < k) {
    // Keep the k heaviest (ties to the earlier expert), renormalised.
    std::array<int, 64> order{};
    std::iota(order.begin(), order.begin() + k, 0);
    std::stable_sort(order.begin(), order.begin() + k, [&](int a, int b) { return weights_(a, 0) > weights_(b, 0); });
    float kept = 0.f;
    for (int i = 0; i < o_.top_k; ++i) kept += weights_(order[static_cast<size_t>(i)], 0);
    for (int i = 0; i < k; ++i) weights_(order[static_cast<size_t>(i)], 0) = i < o_.top_k ? weights_(order[static_cast<size_t>(i)], 0) / kept : 0.f;
  }
  std::fill(action, action + task::kActionSize, 0.f);
  double entropy = 0;
  for (int e = 0; e < k; ++e) {
    const float w = weights_(e, 0);
    weight_sums_[static_cast<size_t>(e)] += w;
    if (w > 0) entropy -= w * std::log(static_cast<double>(w));
    if (w == 0.f) continue;
    float* mean = means_.data() + static_cast<size_t>(e) * task::kActionSize;
    experts_[static_cast<size_t>(e)]->act(obs, 0, mean);
    for (int i = 0; i < task::kActionSize; ++i) action[i] += w * mean[i];
  }
  entropy_sum_ += entropy;
  ++steps_;
}

void GateController::annotate_step(io::Map& r) const {
  const int k = gate_->layout.experts;
  std::vector<float> w(weights_.data(), weights_.data() + k);
  r.put("gate_weights", w);
  const int top = static_cast<int>(std::max_element(w.begin(), w.end()) - w.begin());
  r.put("gate_top", terrain::kind_name(gate_->experts[static_cast<size_t>(top)].kind));
}

void GateController::annotate_episode(io::Map& r) const {
  std::vector<std::string> kinds;
  for (const control::GateExpert& e : gate_->experts) kinds.push_back(terrain::kind_name(e.kind));
  const double n = static_cast<double>(std::max<long long>(1, steps_));
  std::vector<double> mean(weight_sums_.size());
  for (size_t e = 0; e < mean.size(); ++e) mean[e] = weight_sums_[e] / n;
  r.put("gate_experts", kinds).put("gate_mean_weights", mean).put("gate_entropy", entropy_sum_ / n);
}

}  // namespace wh::moe
