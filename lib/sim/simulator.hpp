// The seam between the task and a physics engine: what task::GoalEnv drives, ODE's World or MuJoCo's.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/record.hpp"
#include "robot/model.hpp"
#include "robot/wheely.hpp"
#include "sim/config.hpp"
#include "sim/ground.hpp"

namespace wh::sim {

// Where and how a robot starts: base frame spawn_height above `ground`, facing `heading`, at rest.
struct Spawn {
  std::array<double, 3> ground{0, 0, 0};  // the ground point under the base
  double heading = 0;                     // yaw, rad (0: the base's +x along world +x)
  double height = -1;                     // base frame above the ground point; < 0: SimConfig::spawn_height
  std::vector<double> joint_pos;          // in action order; empty: the default pose
};

// What the simulator knows after each control step (ground truth and sensor readings). Vectors are sized once.
struct State {
  double t = 0;          // simulated time since the last reset, s
  int64_t step = 0;      // control steps since the last reset
  std::array<double, 3> base_pos{};       // base link frame origin, world
  std::array<double, 4> base_quat{1, 0, 0, 0};  // w x y z, world
  std::array<double, 3> base_lin_vel{};   // of the base frame origin, world
  std::array<double, 3> base_ang_vel{};   // world
  std::array<double, 3> base_lin_vel_body{};  // the same two in the base frame
  std::array<double, 3> base_ang_vel_body{};
  std::array<double, 3> imu_ang_vel{};        // gyro: angular velocity in the base frame
  std::array<double, 3> projected_gravity{};  // unit gravity direction in the base frame ((0,0,-1) when level)
  std::array<double, 3> imu_lin_acc{};        // accelerometer: (dv/dt - g) in the base frame, over the control step
  std::vector<double> joint_pos, joint_vel, joint_torque;  // action order
  std::vector<double> joint_target;  // action order: what the motors drove to (the command, ActuatorErrors' delay ago)
  std::vector<uint8_t> body_contact;    // per body: touched the ground during the control step
  std::vector<double> contact_force;    // per body: magnitude of the net ground force, last physics step, N
  std::array<double, 3> ground_force{}; // sum of every ground force on the robot, last physics step, world, N
  double power = 0;    // mean over the control step of sum |tau * qdot| over the driven joints, W
  double energy = 0;   // integral of that since the reset, J
  int contacts = 0;    // ground contact points in the last physics step
  int self_contacts = 0;  // contact points between the robot's own (non-adjacent) links, last physics step
  bool blown_up = false;  // the physics diverged; the other fields hold the last good state. Reset before stepping.
};

// The longest action delay a world takes, in physics steps (0.1 s at the shortest physics step, 1e-5 s).
inline constexpr int kMaxActionDelaySteps = 10000;

// How one episode's actuators differ from the model (drawn per episode by lib/task; the default: not at all).
struct ActuatorErrors {
  int delay_steps = 0;  // whole physics steps between a command (set_action, set_targets) and the motors acting on it
  double lag = 0;       // each command moves the target 1 - lag of the way from the last one (0: all of it)
  // Per driven joint, in action order; empty: 1, 1, 1, 0 and 0 for every joint. strength scales the motor's torque
  // and effort; kp_scale, kd_scale its PD gains; coulomb (N m, or N) and viscous (N m s/rad, or N s/m) friction
  // act on the joint whatever the motor does.
  std::vector<double> strength, kp_scale, kd_scale, coulomb, viscous;
  bool any() const;
};

// The engines an episode can run in. ODE is the default and the one every policy is trained in.
enum class Engine { Ode, Mujoco };
const char* engine_name(Engine e);
// "ode" or "mujoco"; BadValue for option `key` otherwise, and UsageError for mujoco in a build without it.
Engine parse_engine(const std::string& text, const std::string& key = "engine");
// Whether this build can simulate in `e` (MuJoCo only where CMake found libmujoco-dev).
bool engine_available(Engine e);
// The engine's library version ("0.16.2" style for ODE's build, MuJoCo's mj_versionString), for stream headers.
std::string engine_version(Engine e);

struct MujocoSettings;  // sim/mujoco_settings.hpp

// One robot on one ground, reset to a spawn and stepped at the control rate with the project's PD, filling State.
class Simulator {
 public:
  virtual ~Simulator() = default;
  virtual Engine engine() const = 0;
  virtual const robot::Model& model() const = 0;
  virtual const robot::JointMap& joint_map() const = 0;
  virtual const SimConfig& config() const = 0;
  virtual size_t base_body() const = 0;
  size_t action_size() const { return joint_map().size(); }

  // Place the robot at rest in the spawn pose; clears time, energy and the blow-up flag.
  virtual void reset(const Spawn& spawn) = 0;
  // Policy actions (action order): clipped, then scaled about the default pose (legs) or zero (wheels).
  virtual void set_action(const double* action) = 0;
  // Targets directly: position for position-controlled joints, velocity for the others.
  virtual void set_targets(const double* targets) = 0;
  virtual void set_friction(double mu) = 0;
  virtual double friction() const = 0;
  virtual void set_added_base_mass(double kg) = 0;
  virtual double added_base_mass() const = 0;
  // The actuators' delay, lag, strength, gain and friction errors for the episodes from now on (an engine that
  // does not model one of them: UsageError naming it).
  virtual void set_actuator_errors(const ActuatorErrors& e) = 0;
  virtual const ActuatorErrors& actuator_errors() const = 0;
  // Room for a delay of this many physics steps, so that later episodes' errors allocate nothing.
  virtual void reserve_action_delay(int steps) = 0;
  // Replace the terrain (between episodes; the robot should be reset afterwards).
  virtual void set_ground(std::shared_ptr<const Ground> ground) = 0;
  // A push: set the base's horizontal velocity, carrying every link with it.
  virtual void push_base(double vx, double vy) = 0;
  // One control step: `decimation` physics steps, then sensing. No-op once blown up.
  virtual void step() = 0;
  virtual const State& state() const = 0;
  virtual bool blown_up() const = 0;
  // The complete dynamic state, so that a checkpointed episode continues exactly (engines that cannot: Error).
  virtual io::Map save_state() const = 0;
  virtual void load_state(const io::Fields& f) = 0;
};

// A simulator of `engine` for the model on the ground (UsageError for an engine this build lacks).
std::unique_ptr<Simulator> make_simulator(Engine engine, std::shared_ptr<const robot::Model> model,
                                          const SimConfig& config, std::shared_ptr<const Ground> ground,
                                          uint64_t seed);
// The same, MuJoCo with these settings (ignored by ODE).
std::unique_ptr<Simulator> make_simulator(Engine engine, std::shared_ptr<const robot::Model> model,
                                          const SimConfig& config, std::shared_ptr<const Ground> ground,
                                          uint64_t seed, const MujocoSettings& mujoco);

}  // namespace wh::sim
