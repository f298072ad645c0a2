// A controller outside the simulator (rollout and moe-run --obs-in): each control step one record in (the
// observation, or the raw sensors and the task's two commands) and one action record out, written at once, so
// the controller runs in lockstep with wheely-sim's pipe mode or a robot's driver through pipes or FIFOs, with
// exactly the state it keeps in rollout's own episodes (a student's or a gate's history, the mixture's window,
// dwell and blend).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "control/controller.hpp"
#include "io/output_options.hpp"
#include "io/record.hpp"
#include "task/observation.hpp"

namespace wh::eval {

// The action stream a controller writes (wheely-sim's pipe mode reads it): 1.1 adds the header's controller,
// joint and control keys, 1.2 the end record.
inline constexpr int kActionsMinor = 2;
// How long a peer that stopped reading our actions may take to close our input as well, before that counts as a
// closed pipe rather than the end of the run (wheely-sim exits after its last state without reading the answer).
inline constexpr int kPeerExitMs = 1000;

// One controller stepped from outside: turns each input record into its observation, acts, and gives the action
// clipped as the simulator clips it, which is also the next observation's last action.
class LockstepController {
 public:
  // Throws Error unless the controller's robot fills the 16 slots (a robot file, or Wheely's joint names).
  explicit LockstepController(control::Controller& c);

  // Reads the input's header: Error naming the key when it states a control period, joint names, default pose or
  // action scales and gains (wheely-sim's trajectory header does) other than the controller's; its goal
  // (`goal.center`, on a terrain tile) makes the commands of records that hold the base pose instead.
  void read_header(const io::Fields& header);
  // Answers record r: false for a record not to be answered (wheely-sim's blown_up state, after which it starts a
  // new episode and sends its first state); else the action (task::kActionSize values) in `action`. A record with
  // "reset": true or "step": 0 starts a new episode (the controller forgets its state). Throws Error naming the
  // record and field for a record that is not an observation. Allocation-free but for the controller's own work.
  bool answer(const io::Fields& r, double* action);
  // The observation the last answer acted on.
  const float* observation() const { return obs_.data(); }

 private:
  void read_observation(const io::Fields& r);

  control::Controller& controller_;
  std::vector<double> default_pos_;
  std::vector<std::string> joint_names_;
  bool has_goal_ = false;
  std::array<double, 3> goal_{};
  std::array<double, 3> base_pos_{};
  std::array<double, 4> base_quat_{};
  double action_clip_ = 0;
  double control_dt_ = 0;
  bool started_ = false;
  long long steps_ = 0;  // answered since the episode started
  std::array<double, task::kActionSize> last_action_{};
  std::array<double, 3> ang_vel_{}, gravity_{};
  std::array<double, task::kActionSize> joint_pos_{}, joint_vel_{};
  std::array<double, task::kObsSize> obs_in_{};
  std::array<float, task::kObsSize> obs_{};
};

// Runs the controller on the records of `input` (a file, a FIFO or "-" for stdin; wheely.observations or
// wheely.trajectory) until it ends: writes the wheely.actions header to `output` first (before the input is
// opened: a simulator in pipe mode reads that header before it writes its own), then one action record for each
// answered record, each written through at once, and the end record once the input has ended (with its own end
// record, where its version has one). A reader that closes the action stream while records still come is an Error;
// one that also ends the input within kPeerExitMs, or after the input's end, is the end of the run. Returns the
// records answered.
long long run_controller_io(control::Controller& c, const std::string& input, const io::OutputOptions& output,
                            const io::Map& args, const std::string& producer);

}  // namespace wh::eval
