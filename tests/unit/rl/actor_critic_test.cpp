// The actor-critic (lib/rl/actor_critic): sampled actions follow its Gaussian, log-probabilities and values are
// its own, the policy record round trips, and a separate critic reads its own observations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#include <msgpack.hpp>

#include "core/rng.hpp"
#include "io/error.hpp"
#include "rl/actor_critic.hpp"
#include "rl/gaussian.hpp"
#include "rl/storage.hpp"
#include "rl_test_util.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::rl;

TEST(RlActorCritic, SamplesFollowTheGaussianAndRoundTrip) {
  Rng rng(12);
  ActorCritic ac(rl_test::small_spec(), rng);
  ac.std() << 0.5f, 2.0f;
  const int n = 20000;
  nn::Matrix obs = nn::Matrix::Zero(3, n);
  nn::Matrix actions(2, n), means(2, n);
  nn::RowVector logp(n), values(n);
  ac.act(obs, obs, rng, actions, means, logp, values);
  const nn::Matrix noise = actions - means;
  for (int i = 0; i < 2; ++i) {
    const double mean = noise.row(i).cast<double>().mean();
    const double sd = std::sqrt(noise.row(i).cast<double>().array().square().mean());
    EXPECT_NEAR(mean, 0.0, 0.05);
    EXPECT_NEAR(sd, ac.std()[i], 0.03 * ac.std()[i]);
  }
  EXPECT_FLOAT_EQ(logp[7], gaussian_log_prob(&actions(0, 7), &means(0, 7), std::as_const(ac).std().data(), 2));
  EXPECT_EQ(values[0], values[n - 1]);  // same observation, same value

  auto oh = test::unpack(ac.to_map());
  ActorCritic back = ActorCritic::from_fields(io::Fields(oh.get(), "policy.mp: policy"));
  ASSERT_EQ(back.param_count(), ac.param_count());
  EXPECT_EQ(0, std::memcmp(ac.params(), back.params(), ac.param_count() * sizeof(float)));
  EXPECT_EQ(back.spec().actor_hidden, ac.spec().actor_hidden);
  EXPECT_EQ(back.spec().critic_hidden, ac.spec().critic_hidden);
}

TEST(RlActorCritic, SeparateCriticObservations) {
  Rng rng(1);
  ActorCriticSpec s = rl_test::small_spec();
  s.critic_obs_dim = 5;
  ActorCritic ac(s, rng);
  EXPECT_EQ(ac.critic().inputs(), 5);
  RolloutStorage st(2, 3, 3, 5, 2);
  nn::MatrixMap o = st.obs(0);
  nn::MatrixMap co = st.critic_obs(0);
  o.setOnes();
  co.setConstant(0.5f);
  ac.act(o, co, rng, st.actions(0), st.means(0), st.log_probs(0), st.values(0));
  EXPECT_FLOAT_EQ(st.values(0)[2], ac.evaluate(co)(0, 2));
  EXPECT_THROW(ac.act(o, o, rng, st.actions(0), st.means(0), st.log_probs(0), st.values(0)), Error);
}
