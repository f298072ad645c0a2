// The PPO training loop over the goal-reaching task. Physics (task::VecEnv), inference (ActorCritic::act) and
// learning (Ppo::update) are separate phases with their own timers, so each can be parallelised or distributed.
#pragma once
#include <array>
#include <deque>
#include <memory>
#include <string>

#include "control/gate.hpp"
#include "core/comm.hpp"
#include "io/formats.hpp"
#include "nn/normalizer.hpp"
#include "rl/actor_critic.hpp"
#include "rl/ppo.hpp"
#include "rl/storage.hpp"
#include "task/vec_env.hpp"

namespace wh::rl {

using io::kCheckpointFormat;
using io::kPolicyFormat;
using io::kTrainLogFormat;

struct TrainOptions {
  int num_envs = 2048;
  uint64_t seed = 1;
  bool normalize_obs = true;
  nn::NormalizerConfig normalizer;
  int log_window = 200;  // success rate and episode figures over the last N finished episodes
  int critic_warmup = 0;  // iterations at the start of a warm-started run in which only the critic learns
  // A soft gate over these frozen experts instead of a policy (empty: a policy); its history layout.
  std::vector<control::GateExpert> gate_experts;
  int gate_frames = 0, gate_stride = 1;
  // With PpoConfig::gate_label_coef > 0: the kinds on which the gate is taught to weigh the expert of the kind under
  // each robot (privileged, in training only: the gate itself stays blind); each must be one of its experts'.
  std::vector<terrain::Kind> gate_label_kinds;
  double gate_label_after = 0;  // m: a step is labelled once the ground this far behind the base is of its kind too
  // A student: an actor that also reads student_frames earlier observations, student_stride control steps apart,
  // through a 1-D convolution (ActorCriticSpec's encoder sizes). With distill_experts it learns from the expert of
  // the kind under each robot (the student acts, the expert labels: DAgger) instead of from PPO, or from PPO with
  // the teacher's term when PpoConfig::distill_coef > 0.
  bool student = false;
  int student_frames = 0, student_stride = 1;
  std::vector<control::GateExpert> distill_experts;
  // Or the teacher is a trained gate: its mix of its experts, from its own history of each robot.
  std::shared_ptr<const control::Gate> distill_gate;
  // An asymmetric critic: it reads the actor's inputs and every robot's privileged values (task/privileged.hpp),
  // normalised by a running normaliser of their own; the actor, and so the policy file, stays blind.
  bool privileged_critic = false;
};

// Where the wall time of one iteration went.
struct IterationTimes {
  double physics = 0, inference = 0, learning = 0, total = 0;
};

class Trainer {
 public:
  // One grid per terrain kind, each with its kind's name (terrain::kind_name); robot i trains on grid i % K.
  Trainer(const TrainOptions& options, const PpoConfig& ppo, const ActorCriticSpec& net, const sim::SimConfig& sim,
          const task::TaskConfig& task, std::shared_ptr<const robot::Model> model, std::string urdf_xml,
          std::vector<std::shared_ptr<const terrain::TerrainSet>> terrains, std::vector<std::string> terrain_labels,
          Comm* comm = nullptr);

  // Starts from a trained policy's actor (a student's convolution too), action std and observation normaliser;
  // the critic keeps its fresh initialisation. Throws UsageError when the network's shape or history differs.
  void warm_start(const control::Policy& policy);
  // Starts a gate from a trained one's network, action std and normaliser (its experts are already the run's);
  // throws BadValue naming --hidden when the networks differ.
  void warm_start_gate(const control::Gate& gate);

  int iteration() const { return iteration_; }
  long long samples() const { return samples_; }
  // Collect steps_per_env x num_envs samples, then update; returns the wheely.trainlog record.
  io::Map run_iteration();
  const IterationTimes& last_times() const { return times_; }
  double window_success_rate() const;
  double window_mean_reward() const;
  // Over every process's robots (collective when data-parallel: every rank calls it).
  double mean_level() const;
  double mean_level_of_grid(int grid) const;
  // FNV-1a of the parameters' bytes.
  uint64_t parameter_hash() const;

  // The body of a wheely.policy file (a wheely.gate file when training a gate): everything needed to run it with no
  // other flags.
  io::Map policy_map() const;
  // The robot file's text the model came with (policies record it); empty for a bare URDF.
  std::string robot_file_text() const;
  bool trains_gate() const { return !opt_.gate_experts.empty(); }
  // A gate whose experts learn with it (PpoConfig::expert_lr_scale > 0) rather than frozen ones.
  bool trains_experts() const { return trains_gate() && ppo_cfg_.expert_lr_scale > 0; }
  bool distills() const { return !opt_.distill_experts.empty() || opt_.distill_gate != nullptr; }
  // Everything needed to continue exactly where this run is: networks, optimiser, normaliser, generators,
  // curriculum and every environment's physical state (every process's, gathered: a collective).
  io::Map checkpoint_map() const;
  void load_checkpoint(const io::Fields& f);

 private:
  // The iteration's three phases: steps_per_env steps of every robot into the storage (summing the reward terms),
  // the update (PPO or distillation), and the log record (from every process's figures: a collective).
  void collect(std::array<double, task::kTermCount>& step_terms);
  PpoStats update();
  io::Map iteration_record(const PpoStats& stats, std::array<double, task::kTermCount>& step_terms);
  void normalize_into(const float* raw, nn::MatrixMap out);
  // The network's input rows for every robot's current observation: normalised, or a gate's history features
  // and its experts' means.
  void inputs_into(nn::MatrixMap out);
  // Feeds the history (a gate's, a student's) the observations just made (episodes that ended start anew).
  void record_history(bool all_start);
  bool uses_history() const { return trains_gate() || opt_.student; }
  // Checks that frozen experts (a gate's, a student's teachers) run with this run's robot, settings, observations.
  void check_experts_fit(const std::vector<control::GateExpert>& experts, const char* flag) const;
  // Writes column t * N + i of targets_: the mean action of the expert of the kind under robot i now.
  void label_step(int t);
  // Writes sample t * N + i of gate_labels_: the gate's expert of the kind under robot i now where that kind is
  // labelled, else -1.
  void label_gate_step(int t);
  // Folds this step's observations (every rank's) into the normaliser.
  void update_normalizer();
  // The critic's input for the actor's inputs `actor_in`: them, then the privileged values, normalised (by a
  // normaliser that first learns from them when `learn`: the collected steps, not the last values' bootstrap).
  void critic_inputs_into(const nn::ConstMatrixRef& actor_in, nn::MatrixMap out, bool learn);
  // Moves the iteration's finished episodes (every rank's, in rank order) into the window.
  void gather_episodes();
  void load_rank_state(const io::Fields& f);

  TrainOptions opt_;
  std::unique_ptr<Comm> own_comm_;  // one process, when no communicator was given
  Comm* comm_ = nullptr;
  int local_envs_ = 0;              // this process's robots
  double comm_seconds_ = 0;
  PpoConfig ppo_cfg_;
  sim::SimConfig sim_cfg_;
  task::TaskConfig task_cfg_;
  std::shared_ptr<const robot::Model> model_;
  std::string urdf_xml_;
  std::vector<std::string> terrain_labels_;
  std::string terrain_label_;  // the one kind, or "mixed"
  std::unique_ptr<task::VecEnv> venv_;
  Rng rng_;
  std::unique_ptr<ActorCritic> ac_;
  std::unique_ptr<Ppo> ppo_;
  RolloutStorage storage_;
  nn::RunningNormalizer normalizer_;
  nn::Matrix obs_norm_;
  // The privileged critic's: its normaliser, every robot's raw values and the critic's input for the last values.
  nn::RunningNormalizer privileged_normalizer_;
  std::vector<float> privileged_;
  nn::Matrix critic_norm_;
  nn::RowVector last_values_;
  int iteration_ = 0;
  long long samples_ = 0;
  IterationTimes times_;
  struct EpisodeRecord {
    int grid;
    bool success;
    double reward, length, level;
    std::array<double, task::kTermCount> terms;
  };
  std::deque<EpisodeRecord> window_;
  std::vector<EpisodeRecord> new_episodes_;  // finished in this iteration
  nn::RunningNormalizer batch_moments_;
  int input_rows_ = 0;  // the network's observation rows
  control::GateLayout gate_layout_;
  control::FrameLayout history_layout_;  // a gate's or a student's
  control::FrameHistory history_;
  std::vector<std::unique_ptr<control::PolicyController>> gate_experts_;
  // A labelled gate: each kind's expert to weigh there (-1: not labelled), and the iteration's labels.
  std::array<int, terrain::kKindCount> labelled_expert_{};
  std::vector<int32_t> gate_labels_;
  std::vector<float> expert_actions_;  // one expert's actions for every robot
  // Distillation: the teachers, each kind's teacher (-1: none), the kind under each robot, the labels.
  std::vector<std::unique_ptr<control::PolicyController>> teachers_;
  std::array<int, terrain::kKindCount> teacher_of_kind_{};
  std::vector<int> kind_under_;
  nn::Matrix targets_;
  // A gate as the teacher: its history of every robot, its network and its weights and features of this step.
  control::FrameHistory teacher_history_;
  nn::Mlp teacher_gate_;
  nn::Matrix teacher_features_, teacher_weights_;
  std::vector<double> packed_, gathered_;
};

}  // namespace wh::rl
