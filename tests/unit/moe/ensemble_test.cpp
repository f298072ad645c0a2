// The ensemble (lib/moe/ensemble): its action is the mean of its members', each member keeps its own state, and
// members that cannot act on one another's observations, or files that are no controller, are refused by name.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "control/policy.hpp"
#include "core/error.hpp"
#include "io/record.hpp"
#include "moe/ensemble.hpp"
#include "moe/gate.hpp"
#include "task/observation.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::moe;

namespace {

std::unique_ptr<control::Controller> expert(const std::string& kind) {
  return std::make_unique<control::PolicyController>(control::read_policy(test::shipped(kind + ".policy")));
}

std::vector<std::unique_ptr<control::Controller>> members(std::unique_ptr<control::Controller> a,
                                                          std::unique_ptr<control::Controller> b) {
  std::vector<std::unique_ptr<control::Controller>> v;
  v.push_back(std::move(a));
  v.push_back(std::move(b));
  return v;
}

// An observation that changes with the step, so a member with a history sees one.
std::array<float, task::kObsSize> observation(int step) {
  std::array<float, task::kObsSize> obs{};
  for (int i = 0; i < task::kObsSize; ++i)
    obs[static_cast<size_t>(i)] = 0.02f * static_cast<float>((i + step) % 9) - 0.05f;
  return obs;
}

double spread_of(const EnsembleController& e) {
  io::Map r;
  e.annotate_step(r);
  auto oh = test::unpack(r);
  return io::Fields(oh.get(), "step").number("ensemble_spread");
}

}  // namespace

TEST(MoeEnsemble, ActsAsTheMeanOfItsMembers) {
  EnsembleController e(members(expert("flat"), expert("stairs-up")));
  EXPECT_EQ(e.name(), "ensemble");
  auto flat = expert("flat");
  auto stairs = expert("stairs-up");
  std::array<float, task::kActionSize> a{}, f{}, s{};
  double largest_gap = 0;
  for (int step = 0; step < 5; ++step) {
    const auto obs = observation(step);
    e.act(obs.data(), 0.02 * step, a.data());
    flat->act(obs.data(), 0.02 * step, f.data());
    stairs->act(obs.data(), 0.02 * step, s.data());
    double spread = 0;
    for (int j = 0; j < task::kActionSize; ++j) {
      EXPECT_NEAR(a[j], 0.5 * (f[j] + s[j]), 1e-6) << "step " << step << " slot " << j;
      largest_gap = std::max(largest_gap, std::abs(static_cast<double>(f[j] - s[j])));
      spread += 0.25 * (f[j] - s[j]) * (f[j] - s[j]);
    }
    // Each member is half the gap from the mean: the spread is half the distance between the two actions.
    EXPECT_NEAR(spread_of(e), std::sqrt(spread), 1e-5);
  }
  EXPECT_GT(largest_gap, 0.01) << "two different experts should disagree somewhere";
}

TEST(MoeEnsemble, TwoCopiesOfOneMemberActAsIt) {
  EnsembleController e(members(expert("rough-down"), expert("rough-down")));
  auto alone = expert("rough-down");
  std::array<float, task::kActionSize> a{}, b{};
  const auto obs = observation(3);
  e.act(obs.data(), 0, a.data());
  alone->act(obs.data(), 0, b.data());
  for (int j = 0; j < task::kActionSize; ++j) EXPECT_EQ(a[j], b[j]) << "slot " << j;
  EXPECT_EQ(spread_of(e), 0.0);
}

TEST(MoeEnsemble, AMemberWithAHistoryKeepsItsOwnAcrossResetAndClone) {
  // The student reads its own history: the ensemble run twice from reset, or a clone of it, acts alike.
  EnsembleController e(members(expert("flat"), read_ensemble_member(test::shipped("student.policy"))));
  auto twin = e.clone();
  std::vector<float> first, second, cloned;
  std::array<float, task::kActionSize> a{};
  for (int pass = 0; pass < 2; ++pass) {
    e.reset();
    for (int step = 0; step < 8; ++step) {
      const auto obs = observation(step);
      e.act(obs.data(), 0.02 * step, a.data());
      (pass == 0 ? first : second).insert((pass == 0 ? first : second).end(), a.begin(), a.end());
      if (pass == 0) {
        twin->act(obs.data(), 0.02 * step, a.data());
        cloned.insert(cloned.end(), a.begin(), a.end());
      }
    }
  }
  EXPECT_EQ(first, second);
  EXPECT_EQ(first, cloned);
}

TEST(MoeEnsemble, ReadsGatesAndPoliciesByTheirFormat) {
  auto gate = read_ensemble_member(test::shipped("gate.gate"));
  EXPECT_NE(dynamic_cast<GateController*>(gate.get()), nullptr);
  auto policy = read_ensemble_member(test::shipped("flat.policy"));
  EXPECT_NE(dynamic_cast<control::PolicyController*>(policy.get()), nullptr);
  // The first member's step fields come through: a gate's weights.
  EnsembleController e(members(std::move(gate), std::move(policy)));
  std::array<float, task::kActionSize> a{};
  const auto obs = observation(0);
  e.act(obs.data(), 0, a.data());
  io::Map r;
  e.annotate_step(r);
  auto oh = test::unpack(r);
  EXPECT_EQ(io::Fields(oh.get(), "step").floats("gate_weights", 7).size(), 7u);
}

TEST(MoeEnsemble, RefusesTooFewMembersOtherSettingsAndOtherFiles) {
  std::vector<std::unique_ptr<control::Controller>> one;
  one.push_back(expert("flat"));
  EXPECT_EQ(test::error_of<UsageError>([&] { EnsembleController e(std::move(one)); }),
            "an ensemble needs at least two members, got 1");

  auto other = std::make_shared<control::Policy>(*control::read_policy(test::shipped("flat.policy")));
  other->setup.sim.friction = 0.5;
  other->setup.name = "slippery";
  const std::string msg = test::error_of([&] {
    EnsembleController e(members(expert("stairs-up"), std::make_unique<control::PolicyController>(other)));
  });
  EXPECT_NE(msg.find("ensemble member 2 ('slippery') was trained with other simulator settings than the first member"),
            std::string::npos)
      << msg;

  const std::string terrain = test::temp_dir("ensemble") + "/not-a-controller.msgpack";
  {
    io::Map h;
    h.put("format", "wheely.terrain").put("version", "1.2");
    std::ofstream(terrain, std::ios::binary) << h.bytes();
  }
  const std::string bad = test::error_of([&] { read_ensemble_member(terrain); });
  EXPECT_NE(bad.find("expected a wheely.gate or wheely.policy file, got format 'wheely.terrain'"), std::string::npos) << bad;
}
