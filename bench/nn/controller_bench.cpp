// Time one control step of each controller file given: a policy (an expert, a student) or a gate, its network(s)
// alone, no physics: what a robot's computer would run at 50 Hz. Observations drawn around each file's normaliser
// (its mean plus its standard deviation times N(0, 1)), the same for every file; best of five rounds.
// Usage: controller_bench STEPS FILE...   (wheely.policy or wheely.gate files)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "control/gate.hpp"
#include "control/policy.hpp"
#include "core/rng.hpp"
#include "core/error.hpp"
#include "moe/gate.hpp"
#include "task/observation.hpp"

using namespace wh;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: controller_bench STEPS FILE...\n");
    return 2;
  }
  const int steps = std::atoi(argv[1]);
  if (steps < 1) {
    std::fprintf(stderr, "controller_bench: STEPS must be a positive integer, got '%s'\n", argv[1]);
    return 2;
  }
  try {
    std::printf("file,kind,us_per_step\n");
    for (int a = 2; a < argc; ++a) {
      const std::string path = argv[a];
      std::unique_ptr<control::Controller> c;
      const nn::RunningNormalizer* norm = nullptr;
      std::string kind;
      std::shared_ptr<const control::Policy> policy;
      std::shared_ptr<const control::Gate> gate;
      if (path.size() > 5 && path.substr(path.size() - 5) == ".gate") {
        gate = control::read_gate(path);
        c = std::make_unique<moe::GateController>(gate, moe::GateOptions{});
        norm = &gate->normalizer;
        kind = "gate";
      } else {
        policy = control::read_policy(path);
        c = std::make_unique<control::PolicyController>(policy);
        norm = &policy->normalizer;
        kind = policy->student ? "student" : "policy";
      }
      Rng rng(7);
      std::vector<float> obs(static_cast<size_t>(steps) * task::kObsSize);
      const Eigen::VectorXd var = norm->variance();
      for (int s = 0; s < steps; ++s)
        for (int i = 0; i < task::kObsSize; ++i)
          obs[static_cast<size_t>(s) * task::kObsSize + i] =
              static_cast<float>(norm->mean()[i] + std::sqrt(var[i]) * rng.normal());
      std::vector<float> action(task::kActionSize);
      double best = 1e300;
      for (int round = 0; round < 5; ++round) {
        c->reset();
        const auto t0 = std::chrono::steady_clock::now();
        for (int s = 0; s < steps; ++s) c->act(obs.data() + static_cast<size_t>(s) * task::kObsSize, 0.02 * s, action.data());
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      std::printf("%s,%s,%.2f\n", path.c_str(), kind.c_str(), 1e6 * best / steps);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "controller_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
