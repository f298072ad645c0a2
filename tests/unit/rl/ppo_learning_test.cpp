// PPO must learn: a 1-D point mass driven by a force has to reach the origin and stay there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "nn/normalizer.hpp"
#include "rl/actor_critic.hpp"
#include "rl/ppo.hpp"
#include "rl/storage.hpp"

using namespace wh;
using namespace wh::rl;

namespace {

// N point masses: x'' = 2 clip(a, -1, 1), dt 0.1 s, reward -0.1 |x| per step; 50-step episodes that time out
// (bootstrapped), or terminate with -2 when |x| > 2. Starts at x ~ U(-1, 1) at rest, episode clocks staggered.
struct PointMasses {
  std::vector<double> x, v;
  std::vector<int> t;
  Rng rng;
  static constexpr int kEpisode = 50;

  PointMasses(int n, uint64_t seed) : x(n), v(n), t(n), rng(seed) {
    for (int i = 0; i < n; ++i) {
      reset(i);
      t[static_cast<size_t>(i)] = static_cast<int>(rng.below(kEpisode));
    }
  }
  void reset(int i) {
    x[static_cast<size_t>(i)] = rng.uniform(-1, 1);
    v[static_cast<size_t>(i)] = 0;
    t[static_cast<size_t>(i)] = 0;
  }
  void observe(nn::MatrixMap obs) const {
    for (size_t i = 0; i < x.size(); ++i) {
      obs(0, static_cast<Eigen::Index>(i)) = static_cast<float>(x[i]);
      obs(1, static_cast<Eigen::Index>(i)) = static_cast<float>(v[i]);
    }
  }
  void step(const nn::MatrixMap& actions, nn::RowVectorMap rewards, nn::RowVectorMap dones, nn::RowVectorMap time_outs) {
    for (size_t i = 0; i < x.size(); ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      const double a = std::clamp(static_cast<double>(actions(0, e)), -1.0, 1.0);
      v[i] += 2.0 * a * 0.1;
      x[i] += v[i] * 0.1;
      ++t[i];
      double r = -0.1 * std::fabs(x[i]);
      const bool fell = std::fabs(x[i]) > 2.0;
      const bool timeout = !fell && t[i] >= kEpisode;
      if (fell) r = -2.0;
      rewards[e] = static_cast<float>(r);
      dones[e] = fell || timeout ? 1.f : 0.f;
      time_outs[e] = timeout ? 1.f : 0.f;
      if (fell || timeout) reset(static_cast<int>(i));
    }
  }
};

}  // namespace

TEST(RlPpoLearning, PointMassReachesTheOrigin) {
  const int envs = 64, steps = 24, iterations = 40;
  Rng rng(2024);
  ActorCriticSpec spec;
  spec.obs_dim = 2;
  spec.action_dim = 1;
  spec.actor_hidden = {32, 32};
  spec.critic_hidden = {32, 32};
  ActorCritic ac(spec, rng);
  PpoConfig config;
  config.steps_per_env = steps;
  config.entropy_coef = 0.0;
  RolloutStorage storage(steps, envs, 2, 0, 1);
  Ppo ppo(config, ac, storage.size());
  ac.reserve(std::max(envs, ppo.minibatch_size()));
  nn::RunningNormalizer normalizer(2);
  PointMasses sim(envs, 7);
  nn::Matrix raw(2, envs), last_obs(2, envs);

  std::vector<double> mean_reward;
  for (int it = 0; it < iterations; ++it) {
    for (int t = 0; t < steps; ++t) {
      sim.observe(nn::MatrixMap(raw.data(), 2, envs));
      normalizer.update(raw);
      normalizer.normalize(raw, storage.obs(t));
      ac.act(storage.obs(t), storage.obs(t), rng, storage.actions(t), storage.means(t), storage.log_probs(t),
             storage.values(t));
      storage.set_stds(t, std::as_const(ac).std());
      sim.step(storage.actions(t), storage.rewards(t), storage.dones(t), storage.time_outs(t));
    }
    sim.observe(nn::MatrixMap(raw.data(), 2, envs));
    normalizer.normalize(raw, last_obs);
    const nn::ConstMatrixMap last = ac.evaluate(last_obs);
    storage.compute_returns(nn::ConstRowVectorMap(last.data(), envs), static_cast<float>(config.gamma),
                            static_cast<float>(config.lambda));
    mean_reward.push_back(storage.all_rewards().cast<double>().mean());
    const PpoStats s = ppo.update(storage, rng);
    ASSERT_TRUE(std::isfinite(s.value_loss));
  }
  auto average = [&](int from, int to) {
    double sum = 0;
    for (int i = from; i < to; ++i) sum += mean_reward[static_cast<size_t>(i)];
    return sum / (to - from);
  };
  const double start = average(0, 5), end = average(iterations - 5, iterations);
  // Doing nothing keeps |x| ~ U(0, 1): -0.05 per step, and the initial noisy policy does worse. Reaching the origin
  // within a second of each 5 s episode and holding it averages about -0.005 per step.
  EXPECT_LT(start, -0.04);
  EXPECT_GT(end, -0.01) << "start " << start << ", end " << end;
}
