// Settings of the goal-reaching task (paper section III.E): observations, rewards, terminations, curriculum and
// domain randomisation. Defaults are the paper's and the authors' values where they gave them.
#pragma once
#include <array>
#include <string>

namespace wh::task {

// Reward terms, in the order they are reported. Per-step terms are multiplied by the control dt (as legged_gym);
// event terms (success, termination) are paid once, unscaled.
enum Term {
  kProximity,      // - planar distance to the goal (Table I)
  kPosition,       // +1 while within position_radius (Table I)
  kHeading,        // - |heading error| (Table I)
  kSuccess,        // +1 on reaching success_radius, which also cancels the termination penalty (Table I)
  kProgress,       // planar approach speed to the goal (m/s): shaping, ours, not in Table I (scale 0 = the paper)
  kTurn,           // rate at which |heading error| shrinks (rad/s): shaping, ours, not in Table I (scale 0 = the paper)
  kTorques,        // - sum tau^2
  kDofAcc,         // - sum ((qdot - qdot_prev) / dt)^2
  kActionRate,     // - sum (a - a_prev)^2
  kCollision,      // - number of non-wheel links touching the ground, other than those that end the episode
  kDofPosLimits,   // - sum of overshoot beyond the soft joint limits
  kTermination,    // -1 on a fall (not on time-out, not on success)
  kTermCount
};
const char* term_name(int term);

struct TaskConfig {
  // Episode
  double episode_length_s = 60;
  double success_radius = 0.1;    // ends the episode as a success (planar)
  double position_radius = 0.25;  // pays the position reward; also the 'reached' command
  double max_tilt = 1.2;          // rad: the base tipped over past this ends the episode as a fall
  double fall_below = 1.0;        // m below the tile's lowest ground: fell off the edge

  // Observations (blind): scales as legged_gym; noise is uniform in +-(level x scale) per element
  double obs_scale_ang_vel = 0.25, obs_scale_gravity = 1.0, obs_scale_dof_pos = 1.0, obs_scale_dof_vel = 0.05;
  double obs_scale_heading = 1.0;
  double obs_clip = 100;
  bool obs_noise = false;
  bool obs_noise_gaussian = false;  // Gaussian noise, standard deviation level x scale, instead of uniform
  double noise_level = 1.0;
  double noise_ang_vel = 0.2, noise_gravity = 0.05, noise_dof_pos = 0.01, noise_dof_vel = 1.5, noise_heading = 0.05;

  // Reward scales (per-step terms times dt). Authors' Wheely values, with the success bonus of Table I.
  std::array<double, kTermCount> scale{
      0.1,      // proximity
      10.0,     // position
      1.0,      // heading
      10.0,     // success (once)
      2.0,      // progress: without it the 60 s return barely depends on moving (docs/training.md)
      1.0,      // turn: pays turning towards the goal at once, not only through |heading error| later
      -2.5e-7,  // torques  (scales of penalties carry their sign, as in legged_gym)
      -2.5e-7,  // dof_acc
      -1e-4,    // action_rate
      -2.5,     // collision
      -10.0,    // dof_pos_limits
      -200.0 * 0.02,  // termination (once): the authors' -200 times their dt
  };
  double soft_dof_pos_limit = 0.9;  // fraction of the URDF range beyond which dof_pos_limits counts

  // Curriculum (game-inspired, position-based)
  int initial_levels = 8;        // robots start spread evenly over levels 1..initial_levels
  bool curriculum = true;        // false: robots stay on their starting level
  double demote_fraction = 0.5;  // demoted when it covered less than this fraction of the distance to the goal

  // Domain randomisation
  bool randomize_friction = true;
  double friction_min = 0.25, friction_max = 1.25;
  bool randomize_base_mass = true;
  double added_mass_min = 0.0, added_mass_max = 1.5;  // kg
  bool push_robots = false;
  double push_interval_s = 15, push_max_vel = 1.0;
  bool push_impulse = false;  // a push adds the drawn velocity to the base's; false: sets it to it (legged_gym)
  bool random_start_time = true;  // stagger the first episodes' lengths so resets spread out (legged_gym)

  // What a real robot does that the model does not, drawn per episode from the environment's generator (all 0:
  // the model as built, and not one draw made). Observation noise, pushes and payload (added-mass) are above.
  struct Hardware {
    double latency_min = 0, latency_max = 0;  // s: the delay of the commanded targets, in whole physics steps
    double action_lag_max = 0;     // each command moves the applied target 1 - lag of the way, lag in [0, max]
    double imu_gyro_bias = 0;      // rad/s: each gyro axis's bias in [-b, b]
    double imu_tilt_bias = 0;      // rad: the IMU's mounting roll and pitch in [-b, b] (turns the gravity vector)
    double motor_strength_error = 0;  // each motor's torque and effort scaled by a factor in [1 - e, 1 + e]
    double kp_error = 0, kd_error = 0;  // each motor's PD gains scaled by factors in [1 - e, 1 + e]
    double joint_friction_max = 0;  // N m: each joint's Coulomb friction in [0, max]
    double joint_damping_max = 0;   // N m s/rad: each joint's viscous friction in [0, max]
    bool any() const;
  };
  Hardware hardware;

  // Throws UsageError naming the first setting out of range.
  void validate() const;
};

}  // namespace wh::task
