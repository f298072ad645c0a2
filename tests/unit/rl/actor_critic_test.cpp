// The actor-critic (lib/rl/actor_critic): sampled actions follow its Gaussian, log-probabilities and values are
// its own, the policy record round trips, and a separate critic reads its own observations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#include <msgpack.hpp>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "rl/actor_critic.hpp"
#include "rl/gaussian.hpp"
#include "rl/storage.hpp"
#include "rl_test_util.hpp"
#include "../test_support.hpp"
#include "nn/gate_mix.hpp"

using namespace wh;
using namespace wh::rl;

namespace {

// The gradient mean_backward writes for loss = sum(means .* c) (plus a gate's label term, with `gate`) against
// central differences of that loss, for the parameters from `begin` to `end` (the actor's); the last mean_forward
// may be on any input.
void expect_actor_gradient_matches_finite_differences(ActorCritic& ac, const nn::Matrix& obs, const nn::Matrix& c,
                                                      size_t begin, size_t end, const char* what,
                                                      const GateTerms& gate = {}) {
  auto loss = [&]() {
    double l = static_cast<double>((ac.mean_forward(obs).array() * c.array()).sum());
    if (gate.labels) l += gate.label_coef * nn::gate_label_loss(ac.gate_weights(), gate.labels);
    return l;
  };
  loss();
  ac.mean_backward(c, obs, gate);
  const std::vector<float> grads(ac.grads(), ac.grads() + end);
  for (size_t p = begin; p < end; ++p) {
    const float keep = ac.params()[p];
    ac.params()[p] = keep + 1e-3f;
    const double up = loss();
    ac.params()[p] = keep - 1e-3f;
    const double down = loss();
    ac.params()[p] = keep;
    EXPECT_NEAR(grads[p], (up - down) / 2e-3, 2e-3) << what << " parameter " << p;
  }
}

// A gate over 2 experts with 2 actions: 3 feature rows for its 5-unit network, then `expert_rows` rows.
ActorCriticSpec small_gate_spec(int expert_rows) {
  ActorCriticSpec spec;
  spec.obs_dim = 3 + expert_rows;
  spec.action_dim = 2;
  spec.experts = 2;
  spec.actor_hidden = {5};
  spec.critic_hidden = {4};
  spec.activation = nn::Activation::tanh;
  return spec;
}

}  // namespace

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

TEST(RlActorCritic, GateMixesTheExpertsMeansAndItsGradientMatchesFiniteDifferences) {
  // 3 feature rows, then 2 experts' 2-dimensional means: the actor reads the features and gives 2 logits.
  const ActorCriticSpec spec = small_gate_spec(2 * 2);
  Rng rng(4);
  ActorCritic ac(spec, rng);
  EXPECT_EQ(ac.actor().inputs(), 3);
  EXPECT_EQ(ac.actor().outputs(), 2);
  nn::Matrix obs(7, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 7; ++i) obs(i, j) = static_cast<float>(rng.uniform(-1, 1));
  const nn::Matrix c = nn::Matrix::Random(2, 3);
  const nn::Matrix mu = ac.mean_forward(obs);
  const nn::Matrix w = ac.gate_weights();
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(mu(i, j), w(0, j) * obs(3 + i, j) + w(1, j) * obs(5 + i, j), 1e-6);
  expect_actor_gradient_matches_finite_differences(ac, obs, c, 0, ac.actor().param_count(), "actor");
  auto oh = test::unpack(ac.to_map());
  ActorCritic back = ActorCritic::from_fields(io::Fields(oh.get(), "gate.mp: actor_critic"));
  EXPECT_EQ(back.spec().experts, 2);
  EXPECT_EQ(0, std::memcmp(ac.params(), back.params(), ac.param_count() * sizeof(float)));
}

TEST(RlActorCritic, GateLabelTermsGradientMatchesFiniteDifferences) {
  // The gate taught expert 1 on sample 0 and expert 0 on sample 2 (sample 1 unlabelled), beside the mix's loss.
  const ActorCriticSpec spec = small_gate_spec(2 * 2);
  Rng rng(14);
  ActorCritic ac(spec, rng);
  nn::Matrix obs(7, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 7; ++i) obs(i, j) = static_cast<float>(rng.uniform(-1, 1));
  const nn::Matrix c = nn::Matrix::Random(2, 3);
  const int32_t labels[3] = {1, -1, 0};
  expect_actor_gradient_matches_finite_differences(ac, obs, c, 0, ac.actor().param_count(), "labelled gate",
                                                   {0.0, labels, 0.8});
}

TEST(RlActorCritic, GateTrainingItsExpertsMixesTheirNetworksAndEveryGradientMatchesFiniteDifferences) {
  // 3 feature rows, then 2 experts' own 4-row observations; each expert a 4-6-2 network, placed after the std.
  ActorCriticSpec spec = small_gate_spec(2 * 4);
  spec.expert_nets = {{4, {6}, 2, nn::Activation::elu}, {4, {6}, 2, nn::Activation::elu}};
  Rng rng(9);
  ActorCritic ac(spec, rng);
  EXPECT_EQ(ac.actor().inputs(), 3);
  ASSERT_EQ(ac.param_count(), ac.experts_offset() + 2 * ac.expert(0).param_count());
  for (int k = 0; k < 2; ++k)
    for (size_t p = 0; p < ac.expert(k).param_count(); ++p) ac.expert(k).params()[p] = static_cast<float>(rng.uniform(-1, 1));
  nn::Matrix obs(11, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 11; ++i) obs(i, j) = static_cast<float>(rng.uniform(-1, 1));
  // The mix is the weights times each expert's network on its own rows.
  const nn::Matrix mu = ac.mean_forward(obs);
  const nn::Matrix w = ac.gate_weights();
  const nn::Matrix m0 = ac.expert(0).forward(obs.middleRows(3, 4));
  const nn::Matrix m1 = ac.expert(1).forward(obs.middleRows(7, 4));
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(mu(i, j), w(0, j) * m0(i, j) + w(1, j) * m1(i, j), 1e-6);
  // The gate's gradient and both experts' (the parameters after the std).
  const nn::Matrix c = nn::Matrix::Random(2, 3);
  expect_actor_gradient_matches_finite_differences(ac, obs, c, 0, ac.actor().param_count(), "gate");
  expect_actor_gradient_matches_finite_differences(ac, obs, c, ac.experts_offset(), ac.param_count(), "experts");
  // The record carries the experts' networks and reads back to the same parameters.
  auto oh = test::unpack(ac.to_map());
  ActorCritic back = ActorCritic::from_fields(io::Fields(oh.get(), "ckpt.mp: actor_critic"));
  EXPECT_EQ(back.spec().expert_nets, spec.expert_nets);
  ASSERT_EQ(back.param_count(), ac.param_count());
  EXPECT_EQ(0, std::memcmp(ac.params(), back.params(), ac.param_count() * sizeof(float)));
  // A gate with a network too few for its experts is refused.
  spec.expert_nets.pop_back();
  EXPECT_THROW(ActorCritic(spec, rng), UsageError);
}

TEST(RlActorCritic, StudentsConvolutionLearnsThroughMeanBackwardAndRoundTrips) {
  // Three frames of 4 rows: a convolution of 2 filters over 2 frames, stride 1 (4 features), then the head.
  ActorCriticSpec spec;
  spec.obs_dim = 3 * 4;
  spec.action_dim = 2;
  spec.encoder_frames = 3;
  spec.encoder_channels = 2;
  spec.encoder_kernel = 2;
  spec.encoder_stride = 1;
  spec.actor_hidden = {5};
  spec.critic_hidden = {4};
  spec.activation = nn::Activation::tanh;
  Rng rng(8);
  ActorCritic ac(spec, rng);
  EXPECT_EQ(ac.actor().inputs(), 4 + 4);
  EXPECT_EQ(ac.critic().inputs(), 12);
  EXPECT_EQ(ac.critic_offset(), ac.student().param_count());
  nn::Matrix obs(12, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 12; ++i) obs(i, j) = static_cast<float>(rng.uniform(-1, 1));
  const nn::Matrix c = nn::Matrix::Random(2, 3);
  expect_actor_gradient_matches_finite_differences(ac, obs, c, 0, ac.critic_offset(), "student");
  auto oh = test::unpack(ac.to_map());
  ActorCritic back = ActorCritic::from_fields(io::Fields(oh.get(), "student.mp: actor_critic"));
  EXPECT_EQ(back.spec().encoder_frames, 3);
  EXPECT_EQ(back.spec().encoder_kernel, 2);
  ASSERT_EQ(back.param_count(), ac.param_count());
  EXPECT_EQ(0, std::memcmp(ac.params(), back.params(), ac.param_count() * sizeof(float)));
  const nn::Matrix a = ac.mean_forward(obs), b = back.mean_forward(obs);
  EXPECT_EQ(a, b);
  // Frames that do not divide the observation are refused.
  ActorCriticSpec bad = spec;
  bad.encoder_frames = 5;
  EXPECT_THROW(bad.validate("student"), UsageError);
}
