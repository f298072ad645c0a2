// An ensemble of controllers: every control step each member acts on the same observation and the action is the
// mean of theirs. Members are gates, policies or students trained apart (other seeds, other recipes), whose
// mistakes are partly their own, so that the mean of their actions errs less than each (bagging).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "control/controller.hpp"

namespace wh::moe {

class EnsembleController : public control::Controller {
 public:
  // Throws UsageError for fewer than two members, Error unless every member runs with the first one's robot,
  // simulator settings and observations (so that each may act on the same observations).
  explicit EnsembleController(std::vector<std::unique_ptr<control::Controller>> members);

  std::unique_ptr<control::Controller> clone() const override;
  // kind "ensemble" and each member's own description, in order.
  io::Map describe() const override;
  void reset() override;
  void act(const float* obs, double t, float* action) override;
  void see_ground(terrain::Kind k) override;
  // The first member's step fields (a gate's weights), then ensemble_spread: the members' mean distance from the
  // mean action (their disagreement, in action units).
  void annotate_step(io::Map& r) const override;
  void annotate_episode(io::Map& r) const override;

 private:
  std::vector<std::unique_ptr<control::Controller>> members_;
  std::vector<float> actions_;  // members x kActionSize
  double spread_ = 0;
};

// A member from its file: a wheely.gate file is run as a soft gate over its experts, a wheely.policy file (an
// expert, a generalist or a student) by its mean action. Throws Error naming the file for any other format.
std::unique_ptr<control::Controller> read_ensemble_member(const std::string& path);

}  // namespace wh::moe
