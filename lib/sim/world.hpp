// One simulated environment: a robot (from a Model) on a Ground in its own ODE world, stepped at the control rate
// (the default Simulator, and the one training uses).
// Everything the step loop touches is allocated at construction; step() allocates nothing itself.
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "io/record.hpp"
#include "robot/model.hpp"
#include "robot/wheely.hpp"
#include "sim/config.hpp"
#include "sim/ground.hpp"
#include "sim/ode_lcp.hpp"
#include "sim/simulator.hpp"
#include "sim/step_tally.hpp"

struct dxWorld;
struct dxSpace;
struct dxBody;
struct dxJoint;
struct dxJointGroup;
struct dxGeom;
struct dxThreadingImplementation;

namespace wh::sim {

class World final : public Simulator {
 public:
  World(std::shared_ptr<const robot::Model> model, const SimConfig& config, std::shared_ptr<const Ground> ground,
        uint64_t seed = 0);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  Engine engine() const override { return Engine::Ode; }
  const robot::Model& model() const override { return *model_; }
  const robot::JointMap& joint_map() const override { return map_; }
  const SimConfig& config() const override { return cfg_; }
  const Ground& ground() const { return *ground_; }
  Solver solver() const { return solver_; }

  // Place the robot at rest in the spawn pose; clears time, energy and the blow-up flag.
  void reset(const Spawn& spawn) override;
  // Policy actions (action order): clipped, then scaled about the default pose (legs) or zero (wheels).
  void set_action(const double* action) override;
  // Targets directly: position (rad or m) for position-controlled joints, velocity for the others.
  void set_targets(const double* targets) override;
  // Ground friction for this world's contacts (domain randomisation).
  void set_friction(double mu) override;
  double friction() const override { return friction_; }
  // Mass added at the base's centre of mass (domain randomisation; the authors use 0 to 1.5 kg).
  void set_added_base_mass(double kg) override;
  double added_base_mass() const override { return added_mass_; }
  // The actuators' delay, lag, strength, gain and friction errors, for the episodes from now on (the delay line
  // starts full of the current targets; each reset fills it with the reset pose's). UsageError on a negative or
  // non-finite value, a lag of 1 or more, a scale of 0 or a vector that is not one value per joint.
  void set_actuator_errors(const ActuatorErrors& e) override;
  const ActuatorErrors& actuator_errors() const override { return errors_; }
  // Room for a delay of this many physics steps, so that later episodes' errors allocate nothing.
  void reserve_action_delay(int steps) override;
  // The target the motors drive joint k to (action order) in this physics step: the command `delay_steps` ago.
  double motor_target(size_t k) const { return motor_targets()[k]; }
  // Replace the terrain (between episodes; the robot should be reset afterwards).
  void set_ground(std::shared_ptr<const Ground> ground) override;
  // A push: set the base's horizontal velocity, carrying every link with it (joint velocities unchanged).
  void push_base(double vx, double vy) override;

  // One control step: `decimation` physics steps, then sensing. No-op once blown up.
  void step() override;
  // One physics step (tests); the state is not refreshed until sense().
  void physics_step();
  void sense();
  const State& state() const override { return state_; }
  bool blown_up() const override { return state_.blown_up; }
  // Why and where the last blow-up was detected ("non-finite state", "... speed over the limit"; a body index).
  const char* blow_up_reason() const { return blow_up_reason_; }
  int blow_up_body() const { return blow_up_body_; }

  // Where the time goes (SimConfig::profile): seconds in the motor update, collision, the solver (with any
  // re-solves) and the read-back, and counts of physics steps and re-solves.
  struct Timing {
    double control = 0, collision = 0, solver = 0, sensing = 0;
    uint64_t steps = 0, resteps = 0;
  };
  const Timing& timing() const { return timing_; }
  void clear_timing() { timing_ = Timing{}; }

  // Direct access for tests and tools.
  dxWorld* ode_world() const { return world_; }
  dxBody* body(size_t i) const { return bodies_[i]; }
  // The hinge or slider of a driven joint (action order).
  dxJoint* ode_joint(size_t k) const { return motors_[map_.model_joint[k]].joint; }
  size_t base_body() const override { return base_; }
  // Joint torque read back from the motor constraint in the last physics step (action order).
  double applied_torque(size_t k) const { return torque_[k]; }
  // Whether joint k's motor held its rated speed in the last physics step instead of applying the PD.
  bool speed_held(size_t k) const { const Motor& m = motors_[map_.model_joint[k]]; return m.holding && m.max_speed > 0; }
  // Joint position and velocity as ODE reports them now (action order).
  double joint_position(size_t k) const { return q_[k]; }
  double joint_velocity(size_t k) const;
  // Centre-of-mass position of the whole robot, world.
  std::array<double, 3> com_position() const;
  // Kinetic and potential energy of the robot (world frame, potential from z = 0).
  double mechanical_energy() const;
  // The complete dynamic state (bodies, joint unwrapping, controller memory, sensing, episode clock), so that a
  // checkpointed world continues bit-exactly (lib/sim/world_state.cpp). The ground and the model are not included.
  io::Map save_state() const override;
  void load_state(const io::Fields& f) override;

 private:
  struct GeomInfo {
    int body = -1;        // index into the model's bodies, -1 for terrain
    int wheel_joint = -1; // the continuous joint that spins this body, for wheel contacts
  };
  struct Motor {
    dxJoint* joint = nullptr;  // hinge or slider
    dxJoint* motor = nullptr;  // AMotor or LMotor: the PD as one implicit constraint row
    int model_joint = -1;
    bool prismatic = false, continuous = false;
    bool velocity_control = false;
    double kp = 0, kd = 0, effort = 0;
    double max_speed = 0;  // the URDF velocity limit when enforced, else 0
    bool holding = false;  // this step the motor holds max_speed instead of the PD
    bool predicted = false;  // holding on a guess (held last step, reads a hair under): checked after the step
    double pd_vel = 0, pd_gain = 0;  // this step's PD as tau = pd_gain (pd_vel - qd')
    bool unbounded = false;  // this step the motor row is solved without its effort bound (checked after)
    double wrapped = 0;   // last raw hinge angle, to unwrap continuous joints
  };

  void build_robot();
  void apply_gains();
  void advance_delay_line();
  const double* motor_targets() const {
    return errors_.delay_steps > 0 ? &delay_line_[delay_head_ * map_.size()] : target_.data();
  }
  double body_mass(size_t i) const { return model_->bodies[i].mass + (i == base_ ? added_mass_ : 0.0); }
  void apply_motors();
  void read_joints();
  bool check_finite_and_sane();
  void accumulate_contacts();
  void save_bodies();
  void restore_bodies();
  bool fix_motors();
  static void near_callback(void* data, dxGeom* a, dxGeom* b);
  static void self_callback(void* data, dxGeom* a, dxGeom* b);
  void add_contacts(dxGeom* robot_geom, dxGeom* other, bool with_terrain);

  std::shared_ptr<const robot::Model> model_;
  SimConfig cfg_;
  std::shared_ptr<const Ground> ground_;
  robot::JointMap map_;
  Solver solver_ = Solver::QuickStep;
  double friction_ = 1.0;
  double added_mass_ = 0;
  const char* blow_up_reason_ = "";
  int blow_up_body_ = -1;
  uint64_t seed_ = 0;
  uint64_t reorder_seed_ = 0;
  std::unique_ptr<ode::LcpCache> lcp_cache_ = std::make_unique<ode::LcpCache>();
  ActuatorErrors errors_;
  std::vector<double> delay_line_;  // delay_steps + 1 commands of every joint, a ring; delay_head_ the applied one
  size_t delay_head_ = 0;
  // Per model joint (nullptr for those not driven): a motor of two rows about the joint's axis, one holding it still
  // up to its Coulomb friction, one resisting its speed viscously; disabled while no joint has friction.
  std::vector<dxJoint*> friction_motors_;

  dxWorld* world_ = nullptr;
  dxSpace* robot_space_ = nullptr;
  dxSpace* terrain_space_ = nullptr;
  dxJointGroup* contact_group_ = nullptr;
  dxThreadingImplementation* threading_ = nullptr;
  std::vector<dxBody*> bodies_;  // nullptr for a fixed 'world' root
  size_t base_ = 0;
  std::vector<dxGeom*> geoms_;
  std::vector<GeomInfo> geom_info_;
  std::vector<void*> trimesh_data_;
  std::vector<Motor> motors_;            // one per model joint
  std::vector<int> action_of_model_;     // model joint -> action index, -1 if not driven
  std::vector<uint8_t> adjacent_;        // bodies x bodies: share a joint
  std::vector<std::array<double, 3>> axis_;  // per model joint: world axis at the start of this physics step

  // Per physics step buffers
  std::vector<double> q_, qdot_, target_, torque_;  // action order
  std::vector<double> q_model_, qd_model_, tau_model_;  // model joint order
  std::vector<double> q_ref_;  // per model joint: the position its hinge was made at (ODE's zero angle)
  std::vector<robot::Transform> fk_;
  struct ContactRecord {
    int body;
    bool wheel;
  };
  std::vector<ContactRecord> contact_bodies_;
  std::vector<std::array<double, 16>> feedback_;  // dJointFeedback storage (f1 t1 f2 t2), one per contact
  std::vector<std::array<double, 16>> motor_feedback_;
  std::vector<std::array<double, 3>> net_force_;
  std::vector<std::array<double, 13>> saved_;  // per body: position, quaternion, velocities before the step
  bool has_speed_limits_ = false;
  int contact_count_ = 0;
  int self_contact_count_ = 0;
  StepTally tally_;
  State state_;
  Timing timing_;
  using Clock = std::chrono::steady_clock;
};

}  // namespace wh::sim
