// Controllers for the goal-reaching task: each control step they turn the policy's blind observation (52 values,
// task::observation_names) and the episode clock into the task's 16 actions (legs q* = q0 + leg-action-scale a,
// wheels w* = wheel-action-scale a). A controller carries the robot and the settings it must be run with.
#pragma once
#include <memory>
#include <string>

#include "io/record.hpp"
#include "robot/model.hpp"
#include "sim/config.hpp"
#include "task/config.hpp"
#include "terrain/terrain.hpp"

namespace wh::control {

// What a controller must be simulated with: the robot, the simulator and the task settings.
struct Setup {
  std::string name;  // for stream headers and records: "bezier", the policy file's name
  std::shared_ptr<const robot::Model> model;
  sim::SimConfig sim;
  task::TaskConfig task;
};

class Controller {
 public:
  virtual ~Controller() = default;
  const Setup& setup() const { return setup_; }
  const std::string& name() const { return setup_.name; }

  // An independent controller with the same settings (one per thread: act() is not thread-safe).
  virtual std::unique_ptr<Controller> clone() const = 0;
  // The controller's own settings, for stream headers (a gait's parameters, a policy's file and training).
  virtual io::Map describe() const = 0;
  // Forget any state of the previous episode.
  virtual void reset() = 0;
  // The action (task::kActionSize floats) for observation obs (task::kObsSize floats) at episode time t, s.
  // Allocation-free.
  virtual void act(const float* obs, double t, float* action) = 0;
  // The kind of ground under the robot, told before each act() by rollout's runner; only an oracle looks.
  virtual void see_ground(terrain::Kind) {}
  // Adds this controller's own fields to the step record of the step it just acted in (a mixture: which expert).
  virtual void annotate_step(io::Map&) const {}
  // Adds this controller's own fields to the record of the episode just ended (a mixture: its switches).
  virtual void annotate_episode(io::Map&) const {}

 protected:
  explicit Controller(Setup setup) : setup_(std::move(setup)) {}
  Controller(const Controller&) = default;
  Setup setup_;
};

// Throws Error unless a controller of setup `a` may act on the observations made for one of setup `b`: the same
// observations, the robot driven alike (joints, default pose, fall bodies) and the same simulator settings. The
// message is `who` + ": trained with ... than " + `than` (a mixture's or a gate's experts, an ensemble's members).
void check_same_drive(const Setup& a, const Setup& b, const std::string& who, const std::string& than);

struct GaitConfig;
// A built-in controller by name ("bezier") on a model, with default sim and task settings; throws UsageError for
// other names.
std::unique_ptr<Controller> make_builtin(const std::string& name, std::shared_ptr<const robot::Model> model,
                                         const GaitConfig& gait);

}  // namespace wh::control
