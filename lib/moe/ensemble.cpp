// The ensemble as a controller: the mean of its members' actions.
#include "moe/ensemble.hpp"

#include <climits>
#include <cmath>

#include "control/gate.hpp"
#include "control/policy.hpp"
#include "core/error.hpp"
#include "io/formats.hpp"
#include "io/stream.hpp"
#include "moe/gate.hpp"
#include "task/observation.hpp"

namespace wh::moe {
namespace {

control::Setup ensemble_setup(const std::vector<std::unique_ptr<control::Controller>>& members) {
  if (members.size() < 2)
    throw UsageError("an ensemble needs at least two members, got " + std::to_string(members.size()));
  for (size_t i = 1; i < members.size(); ++i)
    control::check_same_drive(members[i]->setup(), members.front()->setup(),
                              "ensemble member " + std::to_string(i + 1) + " ('" + members[i]->name() + "')",
                              "the first member '" + members.front()->name() + "'");
  control::Setup s = members.front()->setup();
  s.name = "ensemble";
  return s;
}

}  // namespace

EnsembleController::EnsembleController(std::vector<std::unique_ptr<control::Controller>> members)
    : Controller(ensemble_setup(members)), members_(std::move(members)),
      actions_(members_.size() * task::kActionSize, 0.f) {}

std::unique_ptr<control::Controller> EnsembleController::clone() const {
  std::vector<std::unique_ptr<control::Controller>> copies;
  for (const auto& m : members_) copies.push_back(m->clone());
  return std::make_unique<EnsembleController>(std::move(copies));
}

io::Map EnsembleController::describe() const {
  std::vector<io::Map> list;
  for (const auto& m : members_) list.push_back(m->describe());
  io::Map d;
  d.put("kind", "ensemble").put("members", list);
  return d;
}

void EnsembleController::reset() {
  for (auto& m : members_) m->reset();
  spread_ = 0;
}

void EnsembleController::see_ground(terrain::Kind k) {
  for (auto& m : members_) m->see_ground(k);
}

void EnsembleController::act(const float* obs, double t, float* action) {
  const size_t n = members_.size();
  for (size_t i = 0; i < n; ++i) members_[i]->act(obs, t, &actions_[i * task::kActionSize]);
  for (int j = 0; j < task::kActionSize; ++j) {
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += actions_[i * task::kActionSize + j];
    action[j] = static_cast<float>(sum / static_cast<double>(n));
  }
  double spread = 0;
  for (size_t i = 0; i < n; ++i) {
    double d2 = 0;
    for (int j = 0; j < task::kActionSize; ++j) {
      const double d = actions_[i * task::kActionSize + j] - action[j];
      d2 += d * d;
    }
    spread += std::sqrt(d2);
  }
  spread_ = spread / static_cast<double>(n);
}

void EnsembleController::annotate_step(io::Map& r) const {
  members_.front()->annotate_step(r);
  r.put("ensemble_spread", spread_);
}

void EnsembleController::annotate_episode(io::Map& r) const { members_.front()->annotate_episode(r); }

std::unique_ptr<control::Controller> read_ensemble_member(const std::string& path) {
  std::string format;
  {
    io::Reader peek(path, "", INT_MAX);
    format = peek.format();
  }
  if (format == io::kGateFormat) return std::make_unique<GateController>(control::read_gate(path), GateOptions{});
  if (format == io::kPolicyFormat) return std::make_unique<control::PolicyController>(control::read_policy(path));
  throw Error(path + ": expected a wheely.gate or wheely.policy file, got format '" + format + "'");
}

}  // namespace wh::moe
