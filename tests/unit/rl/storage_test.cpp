// Rollout storage (lib/rl/storage): GAE against a hand computation with a termination and a bootstrapped
// time-out; normalisation; the t * N + n column layout; gathering.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "rl/storage.hpp"

using namespace wh;
using namespace wh::rl;

namespace {

// T = 3 steps, N = 2 environments. Env 0 times out at t = 1; env 1 terminates at t = 2.
RolloutStorage hand_storage() {
  RolloutStorage s(3, 2, 1, 0, 1);
  const float rewards[3][2] = {{1, 0}, {2, 0}, {3, 1}};
  const float values[3][2] = {{0.5f, 0.1f}, {1.0f, 0.2f}, {1.5f, 0.3f}};
  const float dones[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  const float time_outs[3][2] = {{0, 0}, {1, 0}, {0, 0}};
  for (int t = 0; t < 3; ++t)
    for (int e = 0; e < 2; ++e) {
      s.rewards(t)[e] = rewards[t][e];
      s.values(t)[e] = values[t][e];
      s.dones(t)[e] = dones[t][e];
      s.time_outs(t)[e] = time_outs[t][e];
      s.obs(t)(0, e) = static_cast<float>(10 * t + e);
      s.actions(t)(0, e) = static_cast<float>(-(10 * t + e));
    }
  return s;
}

}  // namespace

TEST(RlGae, MatchesHandComputation) {
  RolloutStorage s = hand_storage();
  const std::vector<float> last{2.0f, 5.0f};
  s.compute_returns(nn::ConstRowVectorMap(last.data(), 2), 0.9f, 0.8f);
  // Env 0 (gamma 0.9, lambda 0.8, last value 2.0):
  //   t=2: delta = 3 + 0.9 * 2.0 - 1.5 = 3.3, A = 3.3, R = 4.8
  //   t=1: time-out: r = 2 + 0.9 * 1.0 = 2.9; done, so delta = 2.9 - 1.0 = 1.9, A = 1.9, R = 2.9
  //   t=0: delta = 1 + 0.9 * 1.0 - 0.5 = 1.4, A = 1.4 + 0.72 * 1.9 = 2.768, R = 3.268
  // Env 1 (terminal at t=2, so its last value 5.0 is ignored):
  //   t=2: delta = 1 - 0.3 = 0.7, A = 0.7, R = 1.0
  //   t=1: delta = 0.9 * 0.3 - 0.2 = 0.07, A = 0.07 + 0.72 * 0.7 = 0.574, R = 0.774
  //   t=0: delta = 0.9 * 0.2 - 0.1 = 0.08, A = 0.08 + 0.72 * 0.574 = 0.49328, R = 0.59328
  const double R[3][2] = {{3.268, 0.59328}, {2.9, 0.774}, {4.8, 1.0}};
  const double A[3][2] = {{2.768, 0.49328}, {1.9, 0.574}, {3.3, 0.7}};
  double mean = 0;
  for (auto& row : A)
    for (double a : row) mean += a / 6;
  double var = 0;
  for (auto& row : A)
    for (double a : row) var += (a - mean) * (a - mean) / 5;  // unbiased, as torch.std
  for (int t = 0; t < 3; ++t)
    for (int e = 0; e < 2; ++e) {
      EXPECT_NEAR(s.returns()[t * 2 + e], R[t][e], 1e-5) << t << "," << e;
      EXPECT_NEAR(s.advantages()[t * 2 + e], (A[t][e] - mean) / (std::sqrt(var) + 1e-8), 1e-5) << t << "," << e;
    }
  // The stored rewards are untouched, so a second call gives the same result.
  EXPECT_EQ(s.all_rewards()[2], 2.0f);
  const nn::RowVector first = s.returns();
  s.compute_returns(nn::ConstRowVectorMap(last.data(), 2), 0.9f, 0.8f);
  EXPECT_EQ(s.returns(), first);
}

TEST(RlGae, NormalisedAdvantagesHaveZeroMeanUnitStd) {
  RolloutStorage s(8, 16, 1, 0, 1);
  for (int t = 0; t < 8; ++t)
    for (int e = 0; e < 16; ++e) {
      s.rewards(t)[e] = static_cast<float>((t * 7 + e * 3) % 5) - 2.0f;
      s.values(t)[e] = 0.1f * static_cast<float>(e);
      s.dones(t)[e] = (t + e) % 6 == 0 ? 1.f : 0.f;
    }
  const std::vector<float> last(16, 0.5f);
  s.compute_returns(nn::ConstRowVectorMap(last.data(), 16), 0.99f, 0.95f);
  const nn::RowVector& a = s.advantages();
  const double mean = a.cast<double>().mean();
  const double sd = std::sqrt((a.cast<double>().array() - mean).square().sum() / static_cast<double>(a.size() - 1));
  EXPECT_NEAR(mean, 0.0, 1e-6);
  EXPECT_NEAR(sd, 1.0, 1e-5);
}

TEST(RlStorage, GatherCopiesTheIndexedSamples) {
  RolloutStorage s = hand_storage();
  const std::vector<float> last{2.0f, 5.0f};
  s.compute_returns(nn::ConstRowVectorMap(last.data(), 2), 0.9f, 0.8f);
  Minibatch mb;
  mb.resize(3, 1, 0, 1);
  const int32_t idx[3] = {5, 0, 3};  // (t=2, e=1), (t=0, e=0), (t=1, e=1)
  s.gather(idx, 3, mb);
  EXPECT_EQ(mb.obs(0, 0), 21.f);
  EXPECT_EQ(mb.obs(0, 1), 0.f);
  EXPECT_EQ(mb.obs(0, 2), 11.f);
  EXPECT_EQ(mb.actions(0, 2), -11.f);
  EXPECT_EQ(mb.old_values[0], 0.3f);
  EXPECT_EQ(mb.returns[1], s.returns()[0]);
  EXPECT_EQ(mb.advantages[2], s.advantages()[3]);
  EXPECT_EQ(&mb.critic_input(), &mb.obs);
  Minibatch wrong;
  wrong.resize(3, 2, 0, 1);
  EXPECT_THROW(s.gather(idx, 3, wrong), Error);
}

TEST(RlStorage, StepTColumnNIsSampleTTimesNPlusN) {
  RolloutStorage s(3, 4, 2, 3, 1);
  EXPECT_EQ(s.size(), 12);
  EXPECT_EQ(s.obs_dim(), 2);
  EXPECT_EQ(s.critic_obs_dim(), 3);
  EXPECT_EQ(s.action_dim(), 1);
  for (int t = 0; t < 3; ++t) {
    EXPECT_EQ(s.obs(t).cols(), 4);
    for (int n = 0; n < 4; ++n) {
      s.obs(t)(1, n) = static_cast<float>(100 * t + n);
      s.critic_obs(t)(2, n) = static_cast<float>(-100 * t - n);
      s.rewards(t)[n] = static_cast<float>(t - n);
      s.values(t)[n] = 0.5f * static_cast<float>(n);
    }
  }
  for (int t = 0; t < 3; ++t)
    for (int n = 0; n < 4; ++n) {
      EXPECT_EQ(s.all_obs()(1, t * 4 + n), static_cast<float>(100 * t + n));
      EXPECT_EQ(s.all_rewards()[t * 4 + n], static_cast<float>(t - n));
      EXPECT_EQ(s.all_values()[t * 4 + n], 0.5f * static_cast<float>(n));
    }
  // The std is state-independent: set_stds copies the policy's into each of step t's columns.
  const std::vector<float> sd{0.7f};
  s.set_stds(1, nn::ConstVectorMap(sd.data(), 1));
  for (int n = 0; n < 4; ++n) EXPECT_EQ(s.stds(1)(0, n), 0.7f);
  // Gathering with separate critic observations copies them too.
  Minibatch mb;
  mb.resize(2, 2, 3, 1);
  const int32_t idx[2] = {11, 4};  // (t=2, n=3), (t=1, n=0)
  s.gather(idx, 2, mb);
  EXPECT_EQ(mb.obs(1, 0), 203.f);
  EXPECT_EQ(mb.critic_obs(2, 0), -203.f);
  EXPECT_EQ(mb.critic_obs(2, 1), -100.f);
  EXPECT_EQ(mb.old_stds(0, 1), 0.7f);
  EXPECT_EQ(&mb.critic_input(), &mb.critic_obs);
}

TEST(RlStorage, BadSizesAreUsageErrors) {
  EXPECT_THROW(RolloutStorage(0, 4, 2, 0, 1), UsageError);
  EXPECT_THROW(RolloutStorage(3, 0, 2, 0, 1), UsageError);
  EXPECT_THROW(RolloutStorage(3, 4, 0, 0, 1), UsageError);
  EXPECT_THROW(RolloutStorage(3, 4, 2, -1, 1), UsageError);
  EXPECT_THROW(RolloutStorage(3, 4, 2, 0, 0), UsageError);
}
