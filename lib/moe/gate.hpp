// The soft gate as a controller: each control step the gate's network reads the current observation and its short
// history and weighs the experts; the action is the weighted mix of their mean actions. With top_k > 0 only the k
// heaviest experts act, their weights renormalised (sparse gating).
#pragma once
#include <memory>
#include <vector>

#include "control/gate.hpp"
#include "control/policy.hpp"

namespace wh::moe {

struct GateOptions {
  int top_k = 0;  // 0: every expert, softly
};

class GateController : public control::Controller {
 public:
  // Throws UsageError for a top_k beyond the gate's experts.
  GateController(std::shared_ptr<const control::Gate> gate, GateOptions o);

  std::unique_ptr<control::Controller> clone() const override;
  io::Map describe() const override;
  void reset() override;
  void act(const float* obs, double t, float* action) override;
  // gate_weights (one per expert, in the file's order), gate_top (the heaviest expert's kind).
  void annotate_step(io::Map& r) const override;
  // gate_experts (their kinds), gate_mean_weights over the episode, gate_entropy (its mean, nats).
  void annotate_episode(io::Map& r) const override;

 private:
  std::shared_ptr<const control::Gate> gate_;
  GateOptions o_;
  std::vector<std::unique_ptr<control::PolicyController>> experts_;
  control::FrameHistory history_;
  nn::Mlp net_;
  nn::Vector features_;
  nn::Matrix weights_;        // experts x 1
  std::vector<float> means_;  // experts x kActionSize
  std::vector<double> weight_sums_;
  double entropy_sum_ = 0;
  long long steps_ = 0;
};

}  // namespace wh::moe
