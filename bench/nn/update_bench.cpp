// Throughput of the PPO update (samples per second per epoch pass) for actor and critic MLPs of a given size.
// Usage: update_bench [hidden=512,256,128] [minibatch=4096] [minibatches=4] [epochs=5] [obs=48] [actions=16]
#include <chrono>
#include <cstdint>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "nn/mlp.hpp"
#include "rl/actor_critic.hpp"
#include "rl/ppo.hpp"
#include "rl/storage.hpp"

using namespace wh;

namespace {

std::vector<int> parse_sizes(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stoi(item));
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<int> hidden = parse_sizes(argc > 1 ? argv[1] : "512,256,128");
  const int minibatch = argc > 2 ? std::atoi(argv[2]) : 4096;
  const int minibatches = argc > 3 ? std::atoi(argv[3]) : 4;
  const int epochs = argc > 4 ? std::atoi(argv[4]) : 5;
  const int obs_dim = argc > 5 ? std::atoi(argv[5]) : 48;
  const int action_dim = argc > 6 ? std::atoi(argv[6]) : 16;
  const int steps = 16;
  const int envs = (minibatch * minibatches + steps - 1) / steps;

  Rng rng(1);
  rl::ActorCriticSpec spec;
  spec.obs_dim = obs_dim;
  spec.action_dim = action_dim;
  spec.actor_hidden = hidden;
  spec.critic_hidden = hidden;
  rl::ActorCritic ac(spec, rng);
  rl::RolloutStorage storage(steps, envs, obs_dim, 0, action_dim);
  rl::PpoConfig config;
  config.epochs = epochs;
  config.minibatches = minibatches;
  rl::Ppo ppo(config, ac, storage.size());
  ac.reserve(std::max(envs, ppo.minibatch_size()));

  // Rollout data from the policy itself; rollout inference is timed too.
  const auto t_roll = std::chrono::steady_clock::now();
  for (int t = 0; t < storage.steps(); ++t) {
    nn::MatrixMap o = storage.obs(t);
    for (Eigen::Index j = 0; j < o.cols(); ++j)
      for (Eigen::Index i = 0; i < o.rows(); ++i) o(i, j) = static_cast<float>(rng.uniform(-1, 1));
    ac.act(o, o, rng, storage.actions(t), storage.means(t), storage.log_probs(t), storage.values(t));
    storage.set_stds(t, std::as_const(ac).std());
    for (int e = 0; e < envs; ++e) {
      storage.rewards(t)[e] = static_cast<float>(rng.normal());
      storage.dones(t)[e] = rng.uniform() < 0.02 ? 1.f : 0.f;
    }
  }
  const double roll_s = seconds_since(t_roll);
  const std::vector<float> last(static_cast<size_t>(envs), 0.f);
  storage.compute_returns(nn::ConstRowVectorMap(last.data(), envs), 0.99f, 0.95f);

  ppo.update(storage, rng);  // warm-up
  // The fastest of several updates: on a shared machine the others measure the neighbours.
  double s = 1e30, cpu = 0;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    ppo.update(storage, rng);
    const double w = seconds_since(t0);
    if (w < s) {
      s = w;
      cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    }
  }
  const double samples = static_cast<double>(ppo.minibatch_size()) * minibatches * epochs;
  std::string h;
  for (int v : hidden) {
    if (!h.empty()) h += '-';
    h += std::to_string(v);
  }
  // FNV-1a of the parameters: equal across runs with the same thread count.
  uint64_t hash = 1469598103934665603ull;
  const auto* bytes = reinterpret_cast<const unsigned char*>(ac.params());
  for (size_t i = 0; i < ac.param_count() * sizeof(float); ++i) hash = (hash ^ bytes[i]) * 1099511628211ull;
  std::printf("hidden %s obs %d actions %d minibatch %d x %d epochs %d threads %d: update %.3f s, %.0f samples/s per "
              "epoch pass (cpu %.3f s); rollout inference %.0f samples/s; params %016llx\n",
              h.c_str(), obs_dim, action_dim, ppo.minibatch_size(), minibatches, epochs, nn::threads(), s,
              samples / s, cpu, storage.size() / roll_s, static_cast<unsigned long long>(hash));
  return 0;
}
