// One simulated environment in MuJoCo: the same robot, ground, PD, rates and State as sim::World, for sim2sim
// evaluation (rollout --engine mujoco). Built only where CMake found MuJoCo (WHEELY_MUJOCO).
#pragma once
#include <memory>
#include <vector>

#include "sim/mujoco_model.hpp"
#include "sim/simulator.hpp"
#include "sim/step_tally.hpp"

namespace wh::sim {

class MujocoWorld final : public Simulator {
 public:
  MujocoWorld(std::shared_ptr<const robot::Model> model, const SimConfig& config, std::shared_ptr<const Ground> ground,
              const MujocoSettings& settings = {});
  ~MujocoWorld() override;
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  Engine engine() const override { return Engine::Mujoco; }
  const robot::Model& model() const override { return *model_; }
  const robot::JointMap& joint_map() const override { return map_; }
  const SimConfig& config() const override { return cfg_; }
  size_t base_body() const override { return 0; }
  const MujocoSettings& settings() const { return settings_; }

  void reset(const Spawn& spawn) override;
  void set_action(const double* action) override;
  void set_targets(const double* targets) override;
  void set_friction(double mu) override;
  double friction() const override { return friction_; }
  void set_added_base_mass(double kg) override;
  double added_base_mass() const override { return added_mass_; }
  // Not modelled yet: UsageError naming the first error set, so that no episode runs without what it asked for.
  void set_actuator_errors(const ActuatorErrors& e) override;
  const ActuatorErrors& actuator_errors() const override { return errors_; }
  // Nothing to reserve while no delay is modelled (UsageError out of 0 to kMaxActionDelaySteps, as the ODE world).
  void reserve_action_delay(int steps) override;
  void set_ground(std::shared_ptr<const Ground> ground) override;
  void push_base(double vx, double vy) override;
  void step() override;
  // One physics step (tests); the state is not refreshed until sense().
  void physics_step();
  void sense();
  const State& state() const override { return state_; }
  bool blown_up() const override { return state_.blown_up; }
  // Why the last blow-up was detected ("non-finite state", "... speed over the limit", "MuJoCo reset: bad qacc").
  const char* blow_up_reason() const { return blow_up_reason_; }
  io::Map save_state() const override;
  void load_state(const io::Fields& f) override;

  // Direct access for tests and the benchmark.
  const mjModel* mj_model() const { return mj_.model.get(); }
  mjData* mj_data() const { return data_; }
  // Physics steps redone because a motor met its effort or rated speed (as the ODE World's resteps).
  long long resteps() const { return resteps_; }

 private:
  enum class Mode { Pd, Upper, Lower, Hold };
  struct Motor {
    int dof = -1, qpos = -1, action = -1;
    bool velocity_control = false;
    double effort = 0, max_speed = 0;
    double gain = 0, vel = 0;  // this step's PD as tau = gain (vel - qd')
    double hold_vel = 0;       // the rated speed it holds, signed
    double qd0 = 0;            // the joint's velocity at the step's start
    Mode mode = Mode::Pd;
    bool held = false;         // held its rated speed last step
    bool predicted = false;    // holding on the tolerance's guess: checked after the step
    double tau = 0;
  };

  void build();
  void apply_modes();
  bool fix_modes(bool first_pass);
  void start_hold(Motor& mo, double qd);
  bool sane();
  void accumulate_contacts();

  std::shared_ptr<const robot::Model> model_;
  SimConfig cfg_;
  MujocoSettings settings_;
  std::shared_ptr<const Ground> ground_;
  robot::JointMap map_;
  MujocoModel mj_;
  mjData* data_ = nullptr;
  bool dirty_ = true;  // the ground changed: compile before the next reset
  double friction_ = 1.0, added_mass_ = 0;
  ActuatorErrors errors_;  // always none (set_actuator_errors)
  std::vector<Motor> motors_;  // one per driven joint, action order
  std::vector<double> target_;
  std::vector<double> saved_;  // qpos, qvel, qacc_warmstart before the step
  StepTally tally_;
  std::vector<std::array<double, 3>> net_force_;
  int bad_warnings_ = 0;
  long long resteps_ = 0;
  const char* blow_up_reason_ = "";
  State state_;
};

}  // namespace wh::sim
