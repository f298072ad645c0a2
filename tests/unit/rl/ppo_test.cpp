// PPO's pieces on fixed numbers (surrogate and value terms, the adaptive rule), the whole
// minibatch gradient against finite differences of an independent double-precision loss, determinism and resume.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "../nn/reference_mlp.hpp"
#include "core/rng.hpp"
#include "core/error.hpp"
#include "rl/actor_critic.hpp"
#include "rl/gaussian.hpp"
#include "rl/ppo.hpp"
#include "rl/storage.hpp"
#include "rl_test_util.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::rl;

namespace {

// The PPO loss in double from parameters laid out as ActorCritic lays them.
struct ReferenceLoss {
  double surrogate = 0, value = 0, entropy = 0, distill = 0, total = 0;
};

ReferenceLoss reference_loss(const ActorCriticSpec& spec, const std::vector<double>& p, const Minibatch& mb,
                             const PpoConfig& c, const nn::Matrix* targets = nullptr) {
  const nn::MlpSpec as = spec.actor_spec(), cs = spec.critic_spec();
  const double* pa = p.data();
  const double* pc = pa + as.param_count();
  const double* ps = pc + cs.param_count();
  const int d = spec.action_dim;
  ReferenceLoss r;
  for (int j = 0; j < mb.size(); ++j) {
    std::vector<double> x(static_cast<size_t>(spec.obs_dim));
    for (int i = 0; i < spec.obs_dim; ++i) x[static_cast<size_t>(i)] = mb.obs(i, j);
    const std::vector<double> mu = nn::reference::reference_forward(as, pa, x);
    const double v = nn::reference::reference_forward(cs, pc, x)[0];
    double logp = 0;
    for (int i = 0; i < d; ++i) {
      const double diff = mb.actions(i, j) - mu[static_cast<size_t>(i)];
      logp += -diff * diff / (2 * ps[i] * ps[i]) - std::log(ps[i]) - kLogSqrt2Pi;
    }
    if (targets)
      for (int i = 0; i < d; ++i) {
        const double e = mu[static_cast<size_t>(i)] - (*targets)(i, j);
        r.distill += e * e / (static_cast<double>(mb.size()) * d);
      }
    const double ratio = std::exp(logp - mb.old_log_probs[j]);
    const double adv = mb.advantages[j];
    r.surrogate += std::max(-adv * ratio, -adv * std::clamp(ratio, 1 - c.clip, 1 + c.clip));
    const double vold = mb.old_values[j], ret = mb.returns[j];
    const double vc = vold + std::clamp(v - vold, -c.clip, c.clip);
    r.value += std::max((v - ret) * (v - ret), (vc - ret) * (vc - ret));
  }
  r.surrogate /= mb.size();
  r.value /= mb.size();
  for (int i = 0; i < d; ++i) r.entropy += 0.5 + kLogSqrt2Pi + std::log(ps[i]);
  r.total = r.surrogate + c.value_coef * r.value - c.entropy_coef * r.entropy + c.distill_coef * r.distill;
  return r;
}

// A minibatch around the current policy, with ratios and value changes on both sides of the clip.
Minibatch perturbed_minibatch(ActorCritic& ac, int m, Rng& rng) {
  const ActorCriticSpec& s = ac.spec();
  Minibatch mb;
  mb.resize(m, s.obs_dim, 0, s.action_dim);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < s.obs_dim; ++i) mb.obs(i, j) = static_cast<float>(rng.uniform(-2, 2));
  const nn::Matrix mu = ac.actor().forward(mb.obs);
  const nn::Matrix v = ac.critic().forward(mb.obs);
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < s.action_dim; ++i) {
      mb.old_means(i, j) = mu(i, j) + static_cast<float>(0.4 * rng.normal());
      mb.old_stds(i, j) = 0.8f;
      mb.actions(i, j) = mb.old_means(i, j) + static_cast<float>(0.8 * rng.normal());
    }
    mb.old_log_probs[j] = gaussian_log_prob(&mb.actions(0, j), &mb.old_means(0, j), &mb.old_stds(0, j), s.action_dim);
    mb.advantages[j] = static_cast<float>(rng.normal());
    mb.old_values[j] = v(0, j) + static_cast<float>(rng.uniform(-0.5, 0.5));
    mb.returns[j] = static_cast<float>(rng.normal());
  }
  return mb;
}

// Random rollout data drawn from the policy itself.
void fill_storage(RolloutStorage& st, ActorCritic& ac, Rng& rng) {
  for (int t = 0; t < st.steps(); ++t) {
    nn::MatrixMap obs = st.obs(t);
    for (int j = 0; j < obs.cols(); ++j)
      for (int i = 0; i < obs.rows(); ++i) obs(i, j) = static_cast<float>(rng.uniform(-1, 1));
    ac.act(obs, obs, rng, st.actions(t), st.means(t), st.log_probs(t), st.values(t));
    st.set_stds(t, std::as_const(ac).std());
    for (int e = 0; e < st.envs(); ++e) {
      st.rewards(t)[e] = static_cast<float>(rng.normal());
      st.dones(t)[e] = rng.uniform() < 0.05 ? 1.f : 0.f;
    }
  }
  const std::vector<float> last(static_cast<size_t>(st.envs()), 0.f);
  st.compute_returns(nn::ConstRowVectorMap(last.data(), st.envs()), 0.99f, 0.95f);
}

}  // namespace

TEST(RlPpoLoss, SurrogateClippingActiveAndInactive) {
  // Inside the clip range both branches agree: loss -A r, gradient -A.
  LossTerm t = surrogate_term(1.1f, 2.f, 0.2f);
  EXPECT_FLOAT_EQ(t.loss, -2.2f);
  EXPECT_FLOAT_EQ(t.grad, -2.f);
  // A > 0, r above 1 + clip: the clipped branch wins and carries no gradient.
  t = surrogate_term(1.5f, 2.f, 0.2f);
  EXPECT_FLOAT_EQ(t.loss, -2.4f);
  EXPECT_FLOAT_EQ(t.grad, 0.f);
  // A > 0, r below 1 - clip: the pessimistic unclipped branch wins.
  t = surrogate_term(0.5f, 2.f, 0.2f);
  EXPECT_FLOAT_EQ(t.loss, -1.f);
  EXPECT_FLOAT_EQ(t.grad, -2.f);
  // A < 0, r above 1 + clip: unclipped wins.
  t = surrogate_term(1.5f, -1.f, 0.2f);
  EXPECT_FLOAT_EQ(t.loss, 1.5f);
  EXPECT_FLOAT_EQ(t.grad, 1.f);
  // A < 0, r below 1 - clip: clipped wins.
  t = surrogate_term(0.5f, -1.f, 0.2f);
  EXPECT_FLOAT_EQ(t.loss, 0.8f);
  EXPECT_FLOAT_EQ(t.grad, 0.f);
}

TEST(RlPpoLoss, ClippedValueLoss) {
  // V moved 0.5 from V_old towards R = 2, beyond the 0.2 clip: the clipped value 1.2 is further from R,
  // (1.2 - 2)^2 = 0.64 > (1.5 - 2)^2 = 0.25, so the clipped branch wins, and outside the clip it has no gradient.
  LossTerm t = value_term(1.5f, 1.0f, 2.0f, 0.2f, true);
  EXPECT_FLOAT_EQ(t.loss, 0.64f);
  EXPECT_FLOAT_EQ(t.grad, 0.f);
  // Inside the clip both branches are (V - R)^2: gradient 2 (V - R).
  t = value_term(1.1f, 1.0f, 2.0f, 0.2f, true);
  EXPECT_NEAR(t.loss, 0.81f, 1e-6);
  EXPECT_NEAR(t.grad, -1.8f, 1e-6);
  // V overshoots past R: the unclipped error is larger and wins.
  t = value_term(1.5f, 1.0f, 0.0f, 0.2f, true);
  EXPECT_FLOAT_EQ(t.loss, 2.25f);
  EXPECT_FLOAT_EQ(t.grad, 3.f);
  // Without clipping: plain squared error.
  t = value_term(1.5f, 1.0f, 2.0f, 0.2f, false);
  EXPECT_FLOAT_EQ(t.loss, 0.25f);
  EXPECT_FLOAT_EQ(t.grad, -1.f);
}

TEST(RlPpoLoss, AdaptiveLearningRateRule) {
  const PpoConfig c;
  EXPECT_DOUBLE_EQ(adapt_learning_rate(1e-3, 0.03, c), 1e-3 / 1.5);    // above 2 x desired
  EXPECT_DOUBLE_EQ(adapt_learning_rate(1e-3, 0.004, c), 1e-3 * 1.5);   // below desired / 2
  EXPECT_DOUBLE_EQ(adapt_learning_rate(1e-3, 0.01, c), 1e-3);          // in the band
  EXPECT_DOUBLE_EQ(adapt_learning_rate(1e-3, 0.02, c), 1e-3);          // the band's top is inclusive
  EXPECT_DOUBLE_EQ(adapt_learning_rate(1e-3, 0.0, c), 1e-3);           // zero KL leaves it
  EXPECT_DOUBLE_EQ(adapt_learning_rate(1e-3, -1e-4, c), 1e-3);         // a negative estimate too
  EXPECT_DOUBLE_EQ(adapt_learning_rate(1.2e-5, 1.0, c), 1e-5);         // floor
  EXPECT_DOUBLE_EQ(adapt_learning_rate(9e-3, 1e-3, c), 1e-2);          // ceiling
}

TEST(RlPpo, MinibatchGradientMatchesFiniteDifferences) {
  Rng rng(17);
  const ActorCriticSpec spec = rl_test::small_spec();
  ActorCritic ac(spec, rng);
  ac.std() << 0.7f, 1.3f;
  PpoConfig c;
  c.entropy_coef = 0.1;
  c.value_coef = 0.7;
  Ppo ppo(c, ac, 48);
  Minibatch mb = perturbed_minibatch(ac, 12, rng);
  const LossStats st = ppo.compute_gradient(mb);
  // Both sides of the clip are exercised.
  EXPECT_GT(st.clip_fraction, 0.0);
  EXPECT_LT(st.clip_fraction, 1.0);

  std::vector<double> p(ac.params(), ac.params() + ac.param_count());
  const ReferenceLoss ref = reference_loss(spec, p, mb, c);
  EXPECT_NEAR(st.surrogate, ref.surrogate, 1e-5);
  EXPECT_NEAR(st.value, ref.value, 1e-5);
  EXPECT_NEAR(st.entropy, ref.entropy, 1e-5);

  const double h = 1e-6;
  for (size_t k = 0; k < p.size(); ++k) {
    std::vector<double> pp = p, pm = p;
    pp[k] += h;
    pm[k] -= h;
    const double fd = (reference_loss(spec, pp, mb, c).total - reference_loss(spec, pm, mb, c).total) / (2 * h);
    EXPECT_NEAR(ac.grads()[k], fd, 2e-4 * std::max(1.0, std::fabs(fd))) << "parameter " << k << " of " << p.size();
  }
}

TEST(RlPpo, GradientWithTheTeachersTermMatchesFiniteDifferences) {
  Rng rng(23);
  const ActorCriticSpec spec = rl_test::small_spec();
  ActorCritic ac(spec, rng);
  PpoConfig c;
  c.entropy_coef = 0.05;
  c.distill_coef = 2.5;
  Ppo ppo(c, ac, 48);
  Minibatch mb = perturbed_minibatch(ac, 12, rng);
  nn::Matrix targets(spec.action_dim, 12);
  for (int j = 0; j < 12; ++j)
    for (int i = 0; i < spec.action_dim; ++i) targets(i, j) = static_cast<float>(rng.uniform(-1, 1));
  const LossStats st = ppo.compute_gradient(mb, &targets);
  std::vector<double> p(ac.params(), ac.params() + ac.param_count());
  const ReferenceLoss ref = reference_loss(spec, p, mb, c, &targets);
  EXPECT_GT(ref.distill, 0.01);
  EXPECT_NEAR(st.distill, ref.distill, 1e-5);
  EXPECT_NEAR(st.surrogate, ref.surrogate, 1e-5);
  const double h = 1e-6;
  for (size_t k = 0; k < p.size(); ++k) {
    std::vector<double> pp = p, pm = p;
    pp[k] += h;
    pm[k] -= h;
    const double fd =
        (reference_loss(spec, pp, mb, c, &targets).total - reference_loss(spec, pm, mb, c, &targets).total) / (2 * h);
    EXPECT_NEAR(ac.grads()[k], fd, 2e-4 * std::max(1.0, std::fabs(fd))) << "parameter " << k << " of " << p.size();
  }
  // Targets of the wrong size are refused, not read past.
  nn::Matrix short_targets(spec.action_dim, 11);
  EXPECT_THROW(ppo.compute_gradient(mb, &short_targets), Error);
}

TEST(RlPpo, KlOfTheCollectingPolicyIsNearZeroAndRaisesTheLearningRate) {
  Rng rng(5);
  ActorCritic ac(rl_test::small_spec(), rng);
  RolloutStorage st(4, 8, 3, 0, 2);
  fill_storage(st, ac, rng);
  PpoConfig c;
  c.epochs = 1;
  c.minibatches = 1;
  Ppo ppo(c, ac, st.size());
  const PpoStats s = ppo.update(st, rng);
  // The first minibatch sees the collecting policy: KL = 2 log(1 + 1e-5), positive and tiny, so lr x 1.5.
  EXPECT_NEAR(s.kl, 2e-5, 1e-6);
  EXPECT_DOUBLE_EQ(s.learning_rate, 1.5e-3);
  EXPECT_EQ(s.updates, 1);
}

TEST(RlPpo, LargeKlLowersTheLearningRate) {
  Rng rng(6);
  ActorCritic ac(rl_test::small_spec(), rng);
  RolloutStorage st(4, 8, 3, 0, 2);
  fill_storage(st, ac, rng);
  // Pretend the data came from a policy whose means were 1 std away: KL = 2 x 0.5 = 1 >> 0.02.
  for (int t = 0; t < 4; ++t) st.means(t).array() += 1.0f;
  PpoConfig c;
  c.epochs = 2;
  c.minibatches = 2;
  Ppo ppo(c, ac, st.size());
  const PpoStats s = ppo.update(st, rng);
  EXPECT_GT(s.kl, 0.5);
  EXPECT_NEAR(s.learning_rate, 1e-3 / std::pow(1.5, 4), 1e-12);
}

TEST(RlPpo, UpdateIsDeterministicAndChangesEveryPart) {
  std::vector<float> result[2];
  std::vector<float> initial;
  for (int run = 0; run < 2; ++run) {
    Rng rng(99);
    ActorCritic ac(rl_test::small_spec(), rng);
    initial.assign(ac.params(), ac.params() + ac.param_count());
    RolloutStorage st(6, 10, 3, 0, 2);
    fill_storage(st, ac, rng);
    Ppo ppo(PpoConfig{}, ac, st.size());
    ppo.update(st, rng);
    result[run].assign(ac.params(), ac.params() + ac.param_count());
    // Actor, critic and std all moved.
    EXPECT_NE(std::memcmp(initial.data(), result[run].data(), ac.critic_offset() * sizeof(float)), 0);
    EXPECT_NE(std::memcmp(initial.data() + ac.critic_offset(), result[run].data() + ac.critic_offset(),
                          (ac.std_offset() - ac.critic_offset()) * sizeof(float)), 0);
    EXPECT_NE(initial.back(), result[run].back());
  }
  EXPECT_EQ(result[0], result[1]);
}

TEST(RlPpo, TheTeachersTermPullsTheMeansToTheTargets) {
  // The same data and update, with and without the term: with it the action means end nearer the targets.
  double error[2];
  for (int with = 0; with < 2; ++with) {
    Rng rng(31);
    ActorCritic ac(rl_test::small_spec(), rng);
    RolloutStorage st(6, 10, 3, 0, 2);
    fill_storage(st, ac, rng);
    nn::Matrix targets = nn::Matrix::Constant(2, st.size(), 0.5f);
    PpoConfig c;
    c.distill_coef = with ? 10.0 : 0.0;
    c.adaptive_lr = false;  // a fixed rate large enough that 80 steps move the means well past PPO's own drift
    c.learning_rate = 1e-2;
    c.epochs = 20;
    Ppo ppo(c, ac, st.size());
    const PpoStats out = ppo.update(st, rng, true, &targets);
    EXPECT_TRUE(out.ppo);
    EXPECT_TRUE(out.distilled);
    EXPECT_GT(out.distill_loss, 0.0);
    Minibatch mb;
    std::vector<int32_t> all(static_cast<size_t>(st.size()));
    for (int i = 0; i < st.size(); ++i) all[static_cast<size_t>(i)] = i;
    mb.resize(st.size(), 3, 0, 2);
    st.gather(all.data(), st.size(), mb);
    error[with] = static_cast<double>((ac.actor().forward(mb.obs).array() - 0.5f).square().mean());
  }
  EXPECT_LT(error[1], 0.5 * error[0]);
}

TEST(RlPpo, TheGateLabelTermPullsTheWeightsToTheLabels) {
  // A gate over 2 experts, the same data and update with and without the term, every other sample labelled expert 1:
  // with it the gate weighs expert 1 more on those samples, and the term's loss is logged.
  double weight[2];
  for (int with = 0; with < 2; ++with) {
    Rng rng(33);
    ActorCriticSpec spec = rl_test::small_spec();
    spec.obs_dim = 3 + 2 * 2;
    spec.experts = 2;
    ActorCritic ac(spec, rng);
    RolloutStorage st(6, 10, spec.obs_dim, 0, 2);
    fill_storage(st, ac, rng);
    std::vector<int32_t> labels(static_cast<size_t>(st.size()));
    for (size_t i = 0; i < labels.size(); ++i) labels[i] = i % 2 ? 1 : -1;
    PpoConfig c;
    c.gate_label_coef = with ? 5.0 : 0.0;
    c.adaptive_lr = false;
    c.learning_rate = 1e-2;
    c.epochs = 20;
    Ppo ppo(c, ac, st.size());
    const PpoStats out = ppo.update(st, rng, true, nullptr, &labels);
    EXPECT_EQ(out.labelled, with == 1);
    EXPECT_EQ(out.gate_label_loss > 0.0, with == 1);
    Minibatch mb;
    std::vector<int32_t> all(static_cast<size_t>(st.size()));
    for (int i = 0; i < st.size(); ++i) all[static_cast<size_t>(i)] = i;
    mb.resize(st.size(), spec.obs_dim, 0, 2);
    st.gather(all.data(), st.size(), mb);
    ac.mean_forward(mb.obs);
    const nn::ConstMatrixMap w = ac.gate_weights();
    double sum = 0;
    for (int j = 1; j < st.size(); j += 2) sum += w(1, j);
    weight[with] = sum / (st.size() / 2);
  }
  EXPECT_GT(weight[1], 0.9);
  EXPECT_GT(weight[1], weight[0] + 0.2);
}

TEST(RlPpo, ResumeFromSavedStateMatchesAnUninterruptedRun) {
  auto iteration = [](ActorCritic& ac, Ppo& ppo, RolloutStorage& st, uint64_t it) {
    Rng rng(1000 + it);
    fill_storage(st, ac, rng);
    ppo.update(st, rng);
  };
  Rng init(3);
  ActorCritic a(rl_test::small_spec(), init);
  RolloutStorage st(5, 6, 3, 0, 2);
  Ppo pa(PpoConfig{}, a, st.size());
  iteration(a, pa, st, 0);
  auto net = test::unpack(a.to_map());
  auto state = test::unpack(pa.state_to_map());
  iteration(a, pa, st, 1);

  ActorCritic b = ActorCritic::from_fields(io::Fields(net.get(), "ckpt.mp: policy"));
  Ppo pb(PpoConfig{}, b, st.size());
  pb.load_state(io::Fields(state.get(), "ckpt.mp: ppo"));
  iteration(b, pb, st, 1);
  EXPECT_EQ(pb.learning_rate(), pa.learning_rate());
  EXPECT_EQ(0, std::memcmp(a.params(), b.params(), a.param_count() * sizeof(float)));
}

TEST(RlPpo, BadConfigurationIsAUsageError) {
  Rng rng(1);
  ActorCritic ac(rl_test::small_spec(), rng);
  PpoConfig c;
  c.minibatches = 0;
  EXPECT_THROW(Ppo(c, ac, 10), UsageError);
  c = PpoConfig{};
  c.clip = 1.5;
  EXPECT_THROW(Ppo(c, ac, 10), UsageError);
  EXPECT_THROW(Ppo(PpoConfig{}, ac, 3), UsageError);  // fewer samples than minibatches
}

TEST(RlPpo, UpdateIsDeterministicWithEigenThreads) {
  // Products large enough for Eigen to split them across its threads.
  const int saved = nn::threads();
  nn::set_threads(2);
  std::vector<float> result[2];
  for (int run = 0; run < 2; ++run) {
    Rng rng(41);
    ActorCriticSpec spec = rl_test::small_spec();
    spec.actor_hidden = {64, 64};
    spec.critic_hidden = {64, 64};
    ActorCritic ac(spec, rng);
    RolloutStorage st(4, 1024, 3, 0, 2);
    fill_storage(st, ac, rng);
    PpoConfig c;
    c.epochs = 2;
    Ppo ppo(c, ac, st.size());
    ppo.update(st, rng);
    result[run].assign(ac.params(), ac.params() + ac.param_count());
  }
  nn::set_threads(saved);
  EXPECT_EQ(result[0], result[1]);
}
