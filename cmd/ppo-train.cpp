// ppo-train: train one PPO expert on one terrain with the goal-reaching task and the game-inspired curriculum.
#include <omp.h>

#include <cstdio>
#include <memory>

#include "app/cli.hpp"
#include "app/setting_flags.hpp"
#include "core/comm.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"
#include "rl/training_run.hpp"
#include "terrain/terrain.hpp"
#ifdef WHEELY_MPI
#include "mpi/mpi_comm.hpp"
#endif

namespace {

// "128,64,32" as layer sizes; throws UsageError naming the flag.
std::vector<int> parse_sizes(const std::string& s, const char* flag) {
  std::vector<int> out;
  for (const std::string& item : wh::split_list(s)) {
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
  wh::app::setup_app(app, name, true);

  wh::rl::TrainingRunOptions o;
  o.robot = wh::app::share_path("robots/wheely.toml");
  o.ppo.entropy_coef = 0.01;
  int threads = 0;
  std::string hidden = "128,64,32", critic_hidden;

  app.add_option("-t,--terrain", o.terrains,
                 "Terrain grid from terrain-gen, or - for stdin; repeat for several kinds (robots spread over them, "
                 "one curriculum per kind)")->required();
  app.add_option("-r,--robot", o.robot, "Robot file (TOML naming its URDF; a bare .urdf takes Wheely's conventions)")
      ->capture_default_str();
  app.add_option("-o,--output", o.output, "Policy file to write (wheely.policy), atomically")->required();
  app.add_option("-l,--log", o.log, "Training log stream (wheely.trainlog), one record per iteration");
  app.add_flag("--json", o.json, "Write the log as JSON Lines");
  app.add_option("-n,--iterations", o.iterations, "Iterations to run (in total, counting a resumed run's)")
      ->check(CLI::Range(1LL, wh::kMaxIterations))
      ->capture_default_str();
  app.add_option("--num-envs", o.train.num_envs, "Parallel robots")->check(CLI::Range(1, 65536))->capture_default_str();
  app.add_option("--seed", o.train.seed, "Random seed")->capture_default_str();
  app.add_option("--threads", threads, "Threads (0: all cores)")->check(wh::app::thread_count())->capture_default_str();
  app.add_option("--checkpoint", o.checkpoint, "Checkpoint file, written every --checkpoint-every iterations and on SIGINT/SIGTERM")
      ->check(wh::app::rewritable_file());
  app.add_option("--checkpoint-every", o.checkpoint_every, "Iterations between checkpoints")
      ->check(CLI::Range(1LL, wh::kMaxIterations))
      ->capture_default_str();
  app.add_option("--resume", o.resume, "Continue from this checkpoint (same seed and threads reproduce the run exactly)");
  app.add_option("--init-policy", o.init_policy,
                 "Start the actor, its action std and the normaliser from this policy file (fine-tuning); the critic "
                 "starts fresh")->group("Network");
  app.add_option("--critic-warmup", o.train.critic_warmup,
                 "Iterations at the start in which only the critic learns (with --init-policy)")
      ->check(CLI::Range(0LL, wh::kMaxIterations))->capture_default_str()->group("Network");
  app.add_flag("--privileged-critic", o.train.privileged_critic,
               "The critic also reads what the robot cannot sense: the kind of ground under it, the ground's height "
               "ahead, its true velocity and the episode's physical errors (the actor, and the policy, stay blind)")
      ->group("Network");
  app.add_option("--gate-expert", o.gate_experts,
                 "KIND=POLICY: train a soft gate over these frozen experts (repeat, one per kind) instead of a "
                 "policy; -o then writes a wheely.gate file. With --init-gate: this file replaces the gate's expert "
                 "of that kind")->group("Gate");
  app.add_option("--init-gate", o.init_gate,
                 "GATE: go on training this gate file (its network, action std, normaliser, history and experts, "
                 "but those --gate-expert replaces) instead of a fresh one; the critic starts fresh")->group("Gate");
  app.add_option("--expert-lr-scale", o.ppo.expert_lr_scale,
                 "Train the gate's experts with it at this fraction of its learning rate (0: the experts stay frozen)")
      ->check(wh::app::finite_range(0.0, 1.0))->capture_default_str()->group("Gate");
  app.add_option("--gate-frames", o.train.gate_frames, "Earlier observations the gate reads besides the current one")
      ->check(CLI::Range(0, 200))->capture_default_str()->group("Gate");
  app.add_option("--gate-stride", o.train.gate_stride, "Control steps between the gate's history frames")
      ->check(CLI::Range(1, 500))->capture_default_str()->group("Gate");
  app.add_option("--gate-entropy-coef", o.ppo.gate_entropy_coef,
                 "Bonus on the entropy of the gate's weights (keeps it from collapsing onto one expert early)")
      ->check(wh::app::finite_range(0.0, 1.0))->capture_default_str()->group("Gate");
  std::string gate_label_kinds = "stairs-up,stairs-down";
  app.add_option("--gate-label-coef", o.ppo.gate_label_coef,
                 "Teach the gate, beside PPO, to weigh the expert of the kind under each robot on the kinds of "
                 "--gate-label-kinds: this times the mean cross-entropy of its weights is added to the loss (the "
                 "kind is known in training only; the gate stays blind)")
      ->check(wh::app::finite_range(0.0, 100.0))->capture_default_str()->group("Gate");
  app.add_option("--gate-label-kinds", gate_label_kinds, "The kinds on which --gate-label-coef teaches the gate")
      ->capture_default_str()->group("Gate");
  app.add_option("--gate-label-after", o.train.gate_label_after,
                 "Metres onto a labelled kind's ground before its steps are labelled (the ground that far behind the "
                 "base of the same kind)")
      ->check(wh::app::finite_range(0.0, 100.0))->capture_default_str()->group("Gate");
  app.add_option("--student-frames", o.train.student_frames,
                 "Train a student: a policy that also reads this many earlier observations through a 1-D convolution")
      ->check(CLI::Range(0, 200))->capture_default_str()->group("Student");
  app.add_option("--student-stride", o.train.student_stride, "Control steps between the student's history frames")
      ->check(CLI::Range(1, 500))->capture_default_str()->group("Student");
  app.add_option("--encoder-channels", o.net.encoder_channels, "Filters of the student's convolution")
      ->check(CLI::Range(1, 1024))->capture_default_str()->group("Student");
  app.add_option("--encoder-kernel", o.net.encoder_kernel, "Frames each filter of the student's convolution spans")
      ->check(CLI::Range(1, 201))->capture_default_str()->group("Student");
  app.add_option("--encoder-stride", o.net.encoder_stride, "Frames between the student's convolution steps")
      ->check(CLI::Range(1, 201))->capture_default_str()->group("Student");
  app.add_option("--distill-expert", o.distill_experts,
                 "KIND=POLICY: distil these experts into the student (repeat, one per kind): at every step the expert "
                 "of the kind under each robot gives the target action, instead of PPO")->group("Student");
  app.add_option("--distill-gate", o.distill_gate,
                 "GATE: distil this gate into the student instead (the target: the gate's mix of its experts)")
      ->group("Student");
  app.add_option("--distill-coef", o.ppo.distill_coef,
                 "With --distill-gate or --distill-expert: train by PPO with this times the distillation loss added "
                 "(0: the distillation loss alone, no PPO)")
      ->check(wh::app::finite_range(0.0, 100.0))->capture_default_str()->group("Student");
  app.add_option("--hidden", hidden, "Actor hidden layer sizes")->capture_default_str()->group("Network");
  app.add_option("--critic-hidden", critic_hidden, "Critic hidden layer sizes (default: as the actor)")->group("Network");
  app.add_option("--init-std", o.net.init_std, "Initial action standard deviation")
      ->check(wh::app::finite_range(0.001, 10.0))->capture_default_str()->group("Network");
  app.add_option("--normalize-obs", o.train.normalize_obs, "Running observation normalisation (true/false)")->capture_default_str()->group("Network");
  app.add_option("--log-window", o.train.log_window, "Episodes averaged for success and reward")
      ->check(CLI::Range(1, 1000000))->capture_default_str();
  // Every PPO number with the range in which training means something (ends of clip and lambda as PpoConfig).
  auto P = [&](const char* flag, double& v, double lo, double hi, const char* help) {
    app.add_option(flag, v, help)->check(wh::app::finite_range(lo, hi))->capture_default_str()->group("PPO");
  };
  app.add_option("--steps-per-env", o.ppo.steps_per_env, "Steps per robot per iteration")
      ->check(CLI::Range(1, 10000))->capture_default_str()->group("PPO");
  app.add_option("--epochs", o.ppo.epochs, "Epochs per update")->check(CLI::Range(1, 1000))->capture_default_str()->group("PPO");
  app.add_option("--minibatches", o.ppo.minibatches, "Minibatches per epoch")
      ->check(CLI::Range(1, 65536))->capture_default_str()->group("PPO");
  P("--gamma", o.ppo.gamma, 0, 1, "Discount");
  P("--lambda", o.ppo.lambda, 0, 1, "GAE lambda");
  P("--clip", o.ppo.clip, 0, 1, "Ratio and value clip (0 and 1 excluded)");
  P("--value-coef", o.ppo.value_coef, 0, 100, "Value loss coefficient");
  P("--entropy-coef", o.ppo.entropy_coef, -1, 1, "Entropy bonus coefficient");
  P("--learning-rate", o.ppo.learning_rate, 1e-9, 1, "Initial learning rate");
  P("--desired-kl", o.ppo.desired_kl, 1e-6, 1, "Target KL of the adaptive learning rate");
  P("--max-grad-norm", o.ppo.max_grad_norm, 1e-6, 1e6, "Gradient norm clip");
  P("--lr-min", o.ppo.lr_min, 1e-12, 1, "Floor of the adaptive learning rate");
  P("--lr-max", o.ppo.lr_max, 1e-12, 1, "Ceiling of the adaptive learning rate (rsl_rl: 1e-2)");
  app.add_option("--clipped-value-loss", o.ppo.clipped_value_loss,
                 "Clip the value loss around the old values, as rsl_rl (true/false)")->capture_default_str()->group("PPO");
  app.add_option("--adaptive-lr", o.ppo.adaptive_lr, "Adapt the learning rate on the KL (true/false)")->capture_default_str()->group("PPO");
  wh::app::add_sim_options(app, o.sim);
  wh::app::add_task_options(app, o.task);

  std::unique_ptr<wh::Comm> comm;
  auto body = [&]() -> int {
    if (threads < 0) throw wh::UsageError("--threads must be >= 0");
    if (threads > 0) omp_set_num_threads(threads);
    // The rollout storage holds every sample of an iteration, hundreds of bytes each: 2^22 of them is gigabytes.
    if (static_cast<long long>(o.train.num_envs) * o.ppo.steps_per_env > (1LL << 22))
      throw wh::UsageError("--num-envs " + std::to_string(o.train.num_envs) + " x --steps-per-env " +
                           std::to_string(o.ppo.steps_per_env) + " samples per iteration: expected at most 4194304");
    o.net.actor_hidden = parse_sizes(hidden, "--hidden");
    o.net.critic_hidden = critic_hidden.empty() ? o.net.actor_hidden : parse_sizes(critic_hidden, "--critic-hidden");
    const bool gate = !o.gate_experts.empty() || !o.init_gate.empty();
    if (o.train.critic_warmup > 0 && o.init_policy.empty() && !gate)
      throw wh::UsageError("--critic-warmup needs --init-policy, --gate-expert or --init-gate");
    if (!gate && (app.count("--gate-entropy-coef") || app.count("--expert-lr-scale") ||
                  app.count("--gate-label-coef") || app.count("--gate-label-kinds") || app.count("--gate-label-after")))
      throw wh::UsageError("--gate-entropy-coef, --expert-lr-scale and --gate-label-* need --gate-expert or --init-gate");
    if ((app.count("--gate-label-kinds") || app.count("--gate-label-after")) && !(o.ppo.gate_label_coef > 0))
      throw wh::UsageError("--gate-label-kinds and --gate-label-after need --gate-label-coef above 0");
    try {
      o.train.gate_label_kinds = wh::terrain::parse_kinds(gate_label_kinds);
    } catch (const wh::UsageError& e) {
      throw wh::UsageError(std::string("--gate-label-kinds: ") + e.what());
    }
    if ((o.gate_experts.empty() || !o.init_gate.empty()) && (app.count("--gate-frames") || app.count("--gate-stride")))
      throw wh::UsageError(o.init_gate.empty() ? "--gate-frames and --gate-stride need --gate-expert"
                                               : "--gate-frames and --gate-stride come from the --init-gate file");
    const bool student_flags = app.count("--student-frames") || app.count("--student-stride") ||
                               app.count("--encoder-channels") || app.count("--encoder-kernel") ||
                               app.count("--encoder-stride");
    if (student_flags && gate)
      throw wh::UsageError("--student-frames and --encoder-* train a student, --gate-expert a gate: give one or the other");
    if (student_flags && !o.init_policy.empty())
      throw wh::UsageError("--student-frames, --student-stride and --encoder-* come from the --init-policy student");
    if ((app.count("--student-stride") || app.count("--encoder-channels") || app.count("--encoder-kernel") ||
         app.count("--encoder-stride")) && !app.count("--student-frames"))
      throw wh::UsageError("--student-stride and --encoder-* need --student-frames");
    const bool teacher = !o.distill_experts.empty() || !o.distill_gate.empty();
    if (teacher && !app.count("--student-frames") && o.init_policy.empty())
      throw wh::UsageError("--distill-expert and --distill-gate teach a student: give --student-frames or an "
                           "--init-policy student");
    if (app.count("--distill-coef") && !teacher)
      throw wh::UsageError("--distill-coef needs a teacher: --distill-gate or --distill-expert");
    if (!o.distill_experts.empty() && !o.distill_gate.empty())
      throw wh::UsageError("--distill-gate and --distill-expert: one teacher, not both");
    o.train.student = app.count("--student-frames") > 0;
    // The robot file's gains, scales, spawn height and observation scales, where the command line gives none.
    wh::app::apply_robot_settings(o.robot, app, o.sim, &o.task);
    return wh::rl::run_training(o, name, wh::app::producer(name), wh::app::args_map(app), *comm);
  };

  return wh::app::run_main(app, name, argc, argv, [&]() {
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
