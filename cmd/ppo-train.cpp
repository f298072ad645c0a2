// ppo-train: train one PPO expert on one terrain with the goal-reaching task and the game-inspired curriculum.
#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "control/policy.hpp"
#include "core/comm.hpp"
#include "io/cli.hpp"
#include "io/error.hpp"
#include "io/limits.hpp"
#include "rl/trainer.hpp"
#include "robot/model.hpp"
#include "task/settings.hpp"
#ifdef WHEELY_MPI
#include "mpi/mpi_comm.hpp"
#endif

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw wh::Error(path + ": cannot read the robot description");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<int> parse_sizes(const std::string& s, const char* flag) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end || v < 1 || v > 4096)
      throw wh::UsageError(std::string(flag) + ": '" + s + "': expected comma-separated layer sizes in 1..4096");
    out.push_back(static_cast<int>(v));
  }
  if (out.empty()) throw wh::UsageError(std::string(flag) + ": expected at least one hidden layer size");
  if (out.size() > 16) throw wh::UsageError(std::string(flag) + ": '" + s + "': expected at most 16 hidden layers");
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string name = "ppo-train";
  CLI::App app{"Train a PPO locomotion expert for Wheely on one terrain (goal-reaching task, curriculum)"};
  wh::io::setup_app(app, name, true);

  std::vector<std::string> terrain_paths;
  std::string init_policy;
  std::string robot_path = wh::io::share_path("robots/wheely.urdf"), output, log_path, checkpoint, resume;
  int iterations = 300, threads = 0, checkpoint_every = 50;
  std::string hidden = "128,64,32", critic_hidden;
  bool json = false;
  wh::rl::TrainOptions topt;
  wh::rl::PpoConfig ppo;
  ppo.entropy_coef = 0.01;
  wh::rl::ActorCriticSpec net;
  wh::sim::SimConfig sim;
  wh::task::TaskConfig task;

  app.add_option("-t,--terrain", terrain_paths,
                 "Terrain grid from terrain-gen, or - for stdin; repeat for several kinds (robots spread over them, "
                 "one curriculum per kind)")->required();
  app.add_option("-r,--robot", robot_path, "Robot URDF")->capture_default_str();
  app.add_option("-o,--output", output, "Policy file to write (wheely.policy), atomically")->required();
  app.add_option("-l,--log", log_path, "Training log stream (wheely.trainlog), one record per iteration");
  app.add_flag("--json", json, "Write the log as JSON Lines");
  app.add_option("-n,--iterations", iterations, "Iterations to run (in total, counting a resumed run's)")
      ->check(CLI::Range(1LL, wh::io::kMaxIterations))
      ->capture_default_str();
  app.add_option("--num-envs", topt.num_envs, "Parallel robots")->check(CLI::Range(1, 65536))->capture_default_str();
  app.add_option("--seed", topt.seed, "Random seed")->capture_default_str();
  app.add_option("--threads", threads, "Threads (0: all cores)")->check(wh::io::thread_count())->capture_default_str();
  app.add_option("--checkpoint", checkpoint, "Checkpoint file, written every --checkpoint-every iterations and on SIGINT/SIGTERM");
  app.add_option("--checkpoint-every", checkpoint_every, "Iterations between checkpoints")
      ->check(CLI::Range(1LL, wh::io::kMaxIterations))
      ->capture_default_str();
  app.add_option("--resume", resume, "Continue from this checkpoint (same seed and threads reproduce the run exactly)");
  app.add_option("--init-policy", init_policy,
                 "Start the actor, its action std and the normaliser from this policy file (fine-tuning); the critic "
                 "starts fresh")->group("Network");
  app.add_option("--critic-warmup", topt.critic_warmup,
                 "Iterations at the start in which only the critic learns (with --init-policy)")
      ->check(CLI::Range(0LL, wh::io::kMaxIterations))->capture_default_str()->group("Network");
  app.add_option("--hidden", hidden, "Actor hidden layer sizes")->capture_default_str()->group("Network");
  app.add_option("--critic-hidden", critic_hidden, "Critic hidden layer sizes (default: as the actor)")->group("Network");
  app.add_option("--init-std", net.init_std, "Initial action standard deviation")
      ->check(CLI::Range(0.001, 10.0))->capture_default_str()->group("Network");
  app.add_option("--normalize-obs", topt.normalize_obs, "Running observation normalisation (true/false)")->capture_default_str()->group("Network");
  app.add_option("--log-window", topt.log_window, "Episodes averaged for success and reward")
      ->check(CLI::Range(1, 1000000))->capture_default_str();
  // Every PPO number with the range in which training means something (ends of clip and lambda as PpoConfig).
  auto P = [&](const char* flag, double& v, double lo, double hi, const char* help) {
    app.add_option(flag, v, help)->check(CLI::Range(lo, hi))->capture_default_str()->group("PPO");
  };
  app.add_option("--steps-per-env", ppo.steps_per_env, "Steps per robot per iteration")
      ->check(CLI::Range(1, 10000))->capture_default_str()->group("PPO");
  app.add_option("--epochs", ppo.epochs, "Epochs per update")->check(CLI::Range(1, 1000))->capture_default_str()->group("PPO");
  app.add_option("--minibatches", ppo.minibatches, "Minibatches per epoch")
      ->check(CLI::Range(1, 65536))->capture_default_str()->group("PPO");
  P("--gamma", ppo.gamma, 0, 1, "Discount");
  P("--lambda", ppo.lambda, 0, 1, "GAE lambda");
  P("--clip", ppo.clip, 0, 1, "Ratio and value clip (0 and 1 excluded)");
  P("--value-coef", ppo.value_coef, 0, 100, "Value loss coefficient");
  P("--entropy-coef", ppo.entropy_coef, -1, 1, "Entropy bonus coefficient");
  P("--learning-rate", ppo.learning_rate, 1e-9, 1, "Initial learning rate");
  P("--desired-kl", ppo.desired_kl, 1e-6, 1, "Target KL of the adaptive learning rate");
  P("--max-grad-norm", ppo.max_grad_norm, 1e-6, 1e6, "Gradient norm clip");
  app.add_option("--clipped-value-loss", ppo.clipped_value_loss,
                 "Clip the value loss around the old values, as rsl_rl (true/false)")->capture_default_str()->group("PPO");
  app.add_option("--adaptive-lr", ppo.adaptive_lr, "Adapt the learning rate on the KL (true/false)")->capture_default_str()->group("PPO");
  wh::task::add_sim_options(app, sim);
  wh::task::add_task_options(app, task);

  std::unique_ptr<wh::Comm> comm;
  auto body = [&]() -> int {
    const bool lead = comm->rank() == 0;  // writes the policy, the log and the checkpoints
    if (iterations < 1) throw wh::UsageError("--iterations must be >= 1");
    if (checkpoint_every < 1) throw wh::UsageError("--checkpoint-every must be >= 1");
    if (threads < 0) throw wh::UsageError("--threads must be >= 0");
    if (threads > 0) omp_set_num_threads(threads);
    // The rollout storage holds every sample of an iteration, hundreds of bytes each: 2^22 of them is gigabytes.
    if (static_cast<long long>(topt.num_envs) * ppo.steps_per_env > (1LL << 22))
      throw wh::UsageError("--num-envs " + std::to_string(topt.num_envs) + " x --steps-per-env " +
                           std::to_string(ppo.steps_per_env) + " samples per iteration: expected at most 4194304");
    net.actor_hidden = parse_sizes(hidden, "--hidden");
    net.critic_hidden = critic_hidden.empty() ? net.actor_hidden : parse_sizes(critic_hidden, "--critic-hidden");

    std::string urdf = read_text(robot_path);
    wh::robot::LoadOptions no_meshes;  // thread-parallel simulation
    no_meshes.allow_meshes = false;
    auto model = std::make_shared<const wh::robot::Model>(wh::robot::load_urdf(robot_path, no_meshes));
    std::vector<std::shared_ptr<const wh::terrain::TerrainSet>> terrains;
    std::vector<std::string> labels;
    int stdin_uses = 0;
    for (const std::string& path : terrain_paths) {
      if (path == "-" && ++stdin_uses > 1) throw wh::UsageError("--terrain: standard input (-) can be read only once");
      auto set = std::make_shared<const wh::terrain::TerrainSet>(wh::terrain::read_terrain(path));
      std::string label = "none";
      if (!set->pieces.empty())
        label = wh::terrain::kind_name({set->pieces[0].type, set->pieces[0].direction});
      for (const std::string& l : labels)
        if (l == label) throw wh::UsageError("--terrain " + path + ": a second grid of kind " + label + " (give one per kind)");
      terrains.push_back(std::move(set));
      labels.push_back(label);
    }
    const std::string label = labels.size() == 1 ? labels[0] : "mixed";
    if (topt.critic_warmup > 0 && init_policy.empty()) throw wh::UsageError("--critic-warmup needs --init-policy");
    wh::rl::Trainer trainer(topt, ppo, net, sim, task, model, urdf, terrains, labels, comm.get());
    if (!init_policy.empty() && resume.empty()) {
      auto p = wh::control::read_policy(init_policy);
      if (p->setup.sim.wheel_action_scale != sim.wheel_action_scale || p->setup.sim.leg_action_scale != sim.leg_action_scale)
        throw wh::UsageError("--init-policy " + init_policy + ": trained with action scales leg " +
                             std::to_string(p->setup.sim.leg_action_scale) + ", wheel " +
                             std::to_string(p->setup.sim.wheel_action_scale) + "; give the same scales");
      if (p->normalize_obs != topt.normalize_obs)
        throw wh::UsageError("--init-policy " + init_policy + ": its observation normalisation differs from --normalize-obs");
      wh::nn::Mlp actor(p->actor_spec);
      std::copy(p->actor_params.begin(), p->actor_params.end(), actor.params());
      try {
        trainer.warm_start(actor, p->action_std, p->normalizer);
      } catch (const wh::UsageError& e) {
        throw wh::UsageError("--init-policy " + init_policy + ": " + e.what());
      }
    }

    long long log_offset = -1;
    if (!resume.empty()) {
      wh::io::Reader r(resume, wh::rl::kCheckpointFormat, 1);
      trainer.load_checkpoint(r.header());
      if (r.header().has("log_bytes")) log_offset = r.header().integer("log_bytes");
      if (lead) std::fprintf(stderr, "%s: resumed %s at iteration %d\n", name.c_str(), resume.c_str(), trainer.iteration());
    }
    wh::io::StreamHeader header;
    header.format = wh::rl::kTrainLogFormat;
    header.producer = wh::io::producer(name);
    header.args = wh::io::args_map(app);
    header.extra.put("terrain", label);
    if (labels.size() > 1) header.extra.put("terrains", labels);
    std::vector<std::string> terms;
    for (int k = 0; k < wh::task::kTermCount; ++k) terms.push_back(wh::task::term_name(k));
    header.extra.put("reward_terms", terms);
    std::unique_ptr<wh::io::Writer> log;
    if (!log_path.empty() && lead) {
      wh::io::WriterOptions lo;
      lo.json = json;
      lo.direct = log_path != "-";
      lo.resume_at = log_offset;
      log = std::make_unique<wh::io::Writer>(log_path, lo);
      if (log_offset < 0) log->write_header(header);
    }

    auto policy_header = [&](const char* format) {
      wh::io::StreamHeader h;
      h.format = format;
      h.producer = wh::io::producer(name);
      h.args = wh::io::args_map(app);
      return h;
    };
    // The log goes in place (replacing an old one) at each checkpoint, before the checkpoint that records its length.
    auto save_checkpoint = [&]() {
      wh::io::Map state = checkpoint.empty() ? wh::io::Map() : trainer.checkpoint_map();  // every rank takes part
      if (!lead) return;
      if (log) log->publish();
      if (checkpoint.empty()) return;
      state.put("log_bytes", log ? log->bytes_written() : 0LL);
      wh::io::write_object_file(checkpoint, policy_header(wh::rl::kCheckpointFormat), state);
    };
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    bool tty = ::isatty(STDERR_FILENO);
    int threads_used = omp_get_max_threads();
    if (lead && comm->size() > 1)
      std::fprintf(stderr, "%s: %d processes, %d robots each\n", name.c_str(), comm->size(), topt.num_envs / comm->size());
    if (lead)
      std::fprintf(stderr, "%s: %d robots on %s, %d threads, %d samples per iteration\n", name.c_str(), topt.num_envs,
                   label.c_str(), threads_used, topt.num_envs * ppo.steps_per_env);
    double elapsed = 0;
    int start_iteration = trainer.iteration();
    // Every rank stops at the same iteration: a signal to any of them stops all.
    bool stop = false;
    while (trainer.iteration() < iterations && !(stop = comm->any(g_signal.load() != 0))) {
      wh::io::Map rec = trainer.run_iteration();
      if (log) log->write(rec);
      const auto& t = trainer.last_times();
      elapsed += t.total;
      int done = trainer.iteration() - start_iteration;
      double left = elapsed / done * (iterations - trainer.iteration());
      const double level = trainer.mean_level();
      if (lead)
        std::fprintf(stderr, "%sit %5d/%d  reward %8.3f  success %5.1f%%  level %5.2f  %7.0f samples/s  %5.0fs left%s",
                   tty ? "\r" : "", trainer.iteration(), iterations, trainer.window_mean_reward(), 100.0 * trainer.window_success_rate(),
                   level, static_cast<double>(topt.num_envs * ppo.steps_per_env) / t.total, left,
                   tty ? "" : "\n");
      if (trainer.iteration() % checkpoint_every == 0) save_checkpoint();
    }
    if (tty && lead) std::fprintf(stderr, "\n");
    const int sig = stop ? (g_signal.load() != 0 ? g_signal.load() : SIGTERM) : 0;
    // The policy first: a run that cannot write it has not succeeded, and leaves an old log as it was.
    wh::io::Map policy = trainer.policy_map();  // every rank takes part
    if (lead) wh::io::write_object_file(output, policy_header(wh::rl::kPolicyFormat), policy);
    if (stop || trainer.iteration() % checkpoint_every != 0) save_checkpoint();
    if (log) log->commit();
    if (stop && lead)
      std::fprintf(stderr, "%s: stopped by signal %d at iteration %d%s\n", name.c_str(), sig, trainer.iteration(),
                   checkpoint.empty() ? "" : ", checkpoint written");
    return stop ? 128 + sig : 0;
  };

  return wh::io::run_main(app, name, argc, argv, [&]() {
#ifdef WHEELY_MPI
    if (wh::mpi::launched_by_mpi()) comm = wh::mpi::world(nullptr, nullptr);
#endif
    if (!comm) comm = std::make_unique<wh::Comm>();
    if (comm->size() == 1) return body();
    try {
      return body();
    } catch (const std::exception& e) {
      // One rank's error would leave the others waiting in a collective: say it, then end them all.
      std::fprintf(stderr, "%s: process %d: %s\n", name.c_str(), comm->rank(), e.what());
      comm->abort(dynamic_cast<const wh::UsageError*>(&e) ? 2 : 1);
      throw;
    }
  });
}
