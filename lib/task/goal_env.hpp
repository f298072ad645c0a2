// One robot doing the goal-reaching task on one tile: blind observations, Table I rewards, terminations.
// It owns its World; the vectorised environment steps many of these in parallel (one per thread at a time).
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "core/rng.hpp"
#include "sim/mujoco_settings.hpp"
#include "sim/simulator.hpp"
#include "sim/world.hpp"
#include "task/config.hpp"
#include "task/observation.hpp"
#include "terrain/terrain.hpp"

namespace wh::task {

// Planar yaw of a w-x-y-z quaternion (the heading of the base's +x axis).
double yaw_of(const std::array<double, 4>& q);
// Angle wrapped into [-pi, pi).
double wrap_angle(double a);
// The task's two commands from a base pose: the planar distance to the goal (m), and the heading error (rad, the
// goal's direction minus the base's yaw, wrapped into [-pi, pi)).
double goal_distance(const std::array<double, 3>& goal, const std::array<double, 3>& pos);
double heading_error(const std::array<double, 3>& goal, const std::array<double, 3>& pos,
                     const std::array<double, 4>& quat);

// Why an episode ended.
enum class EndReason { None, Success, Fall, Timeout, BlowUp };
const char* end_reason_name(EndReason r);

// Outcome of one control step.
struct StepResult {
  double reward = 0;
  std::array<double, kTermCount> terms{};  // each term's contribution (already scaled) this step
  bool done = false;
  bool timeout = false;  // time-out: bootstrapped by PPO, not a failure
  EndReason reason = EndReason::None;
};

// Summary of a finished episode (for the curriculum, the training log and rollout).
struct EpisodeStats {
  bool success = false, fell = false, timeout = false;
  double duration = 0;
  double start_distance = 0, final_distance = 0;
  double distance_covered() const { return start_distance - final_distance; }
  double speed_sum = 0, max_speed = 0, torque_sum = 0;
  long long steps = 0;
  double energy = 0;
  double reward = 0;
  std::array<double, kTermCount> terms{};
  int level = 1;
};

class GoalEnv {
 public:
  // In `engine` (ODE unless told; MuJoCo with `mujoco`'s settings, for sim2sim evaluation).
  GoalEnv(std::shared_ptr<const robot::Model> model, const sim::SimConfig& sim_config, const TaskConfig& task_config,
          uint64_t seed, sim::Engine engine = sim::Engine::Ode, const sim::MujocoSettings& mujoco = {});

  // Start an episode on a piece: spawn on its strip (seeded), goal from the piece; friction and mass randomised.
  // `ground` is the piece's collision geometry (shared between environments).
  void reset(const terrain::Piece& piece, std::shared_ptr<const sim::Ground> ground, int level);
  // Apply an action (kActionSize values), advance one control step, fill obs and return the reward.
  StepResult step(const float* action);
  // Current observation (kObsSize floats), valid after reset and every step.
  const float* observation() const { return obs_.data(); }
  const EpisodeStats& episode() const { return stats_; }
  // The simulator, whichever engine; world(): the ODE World itself (Error in another engine).
  const sim::Simulator& sim() const { return *world_; }
  sim::Simulator& sim() { return *world_; }
  const sim::World& world() const { return ode_world(); }
  sim::World& world() { return const_cast<sim::World&>(ode_world()); }
  const terrain::Piece* piece() const { return piece_; }
  double goal_distance() const;
  // Stagger the episode clock (legged_gym's random episode start), in control steps.
  void set_elapsed_steps(long long steps) { elapsed_offset_ = steps; }
  long long max_steps() const { return max_steps_; }
  // Everything needed to continue this episode exactly (world, task memory, generator); the piece is the caller's.
  io::Map save_state() const;
  void load_state(const io::Fields& f, const terrain::Piece& piece, std::shared_ptr<const sim::Ground> ground);

 private:
  void write_observation();
  const sim::World& ode_world() const;
  double heading_error() const;
  // This episode's hardware errors (TaskConfig::hardware), drawn from the episode's generator.
  void draw_hardware();

  std::shared_ptr<const robot::Model> model_;
  sim::SimConfig sim_cfg_;
  TaskConfig cfg_;
  std::unique_ptr<sim::Simulator> world_;
  std::shared_ptr<const sim::Ground> ground_;
  const terrain::Piece* piece_ = nullptr;
  Rng rng_;
  std::array<double, 3> goal_{};
  std::array<float, kObsSize> obs_{};
  std::array<double, kActionSize> action_{}, last_action_{};
  std::vector<double> prev_joint_vel_;
  std::vector<double> default_pos_, soft_lower_, soft_upper_;
  std::vector<int> terminal_bodies_;   // the robot's fall bodies (contact_roles): touching the ground is a fall
  std::vector<int> penalised_bodies_;  // other non-wheel links: touching the ground costs the collision term
  long long max_steps_ = 0;
  long long elapsed_offset_ = 0;
  double prev_abs_heading_ = 0;  // |heading error| after the last step, for the turn term
  double ground_low_ = 0;
  EpisodeStats stats_;
  // This episode's draws of TaskConfig::hardware: the actuators' errors (their vectors sized once), the gyro's
  // bias and the IMU's mounting roll and pitch (turning the gravity vector it reads by imu_tilt_, a rotation matrix
  // row by row).
  sim::ActuatorErrors actuator_;
  std::array<double, 3> gyro_bias_{};
  std::array<double, 2> imu_roll_pitch_{};
  std::array<double, 9> imu_tilt_{1, 0, 0, 0, 1, 0, 0, 0, 1};
};

}  // namespace wh::task
