// A controller outside the simulator: observation records in, action records out, one each a control step.
#include "eval/controller_io.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>

#include "core/error.hpp"
#include "core/math.hpp"
#include "core/text.hpp"
#include "eval/rollout.hpp"
#include "io/action_input.hpp"
#include "io/formats.hpp"
#include "io/input_file.hpp"
#include "io/stream.hpp"
#include "robot/wheely.hpp"
#include "task/goal_env.hpp"

namespace wh::eval {

namespace {

// The simulator's control settings a controller depends on, by their name in a trajectory header's `control`
// map, with wheely-sim's flag for each (empty: it has none).
struct ControlKey {
  const char* key;
  double sim::SimConfig::*field;
  const char* flag;
};
constexpr ControlKey kControlKeys[] = {
    {"leg_kp", &sim::SimConfig::leg_kp, "--leg-kp"},
    {"leg_kd", &sim::SimConfig::leg_kd, "--leg-kd"},
    {"leg_action_scale", &sim::SimConfig::leg_action_scale, "--leg-action-scale"},
    {"wheel_kp", &sim::SimConfig::wheel_kp, "--wheel-kp"},
    {"wheel_kd", &sim::SimConfig::wheel_kd, "--wheel-kd"},
    {"wheel_action_scale", &sim::SimConfig::wheel_action_scale, "--wheel-action-scale"},
    {"action_clip", &sim::SimConfig::action_clip, ""},
};

// The sensors a raw record holds.
constexpr const char* kSensorKeys[] = {"imu_ang_vel", "projected_gravity", "joint_pos", "joint_vel"};

// Two settings agree when they are equal but for rounding in their text form.
bool differs(double have, double want) { return std::fabs(have - want) > 1e-12 * std::max(1.0, std::fabs(want)); }

// The input header's value against the controller's, as an Error that says how to run the simulator to match.
[[noreturn]] void setting_differs(const io::Fields& h, const std::string& key, double have, double want,
                                  const std::string& hint) {
  throw Error(h.context() + ": '" + key + "' is " + number_text(have) + ", the controller's " + number_text(want) +
              ": expected the settings the controller was trained with" + (hint.empty() ? "" : " (" + hint + ")"));
}

}  // namespace

LockstepController::LockstepController(control::Controller& c) : controller_(c) {
  const control::Setup& s = c.setup();
  const robot::JointMap map = robot::joint_map(*s.model);
  if (!map.wheely || map.size() != static_cast<size_t>(task::kActionSize))
    throw Error(s.model->path + ": a controller needs 12 leg joints and 4 wheels: give a robot file (robots/wheely.toml)");
  default_pos_ = map.default_pos;
  joint_names_ = map.names;
  action_clip_ = s.sim.action_clip;
  control_dt_ = s.sim.control_dt();
}

void LockstepController::read_header(const io::Fields& h) {
  const sim::SimConfig& sim = controller_.setup().sim;
  if (h.has("control_dt") && differs(h.number("control_dt"), control_dt_))
    setting_differs(h, "control_dt", h.number("control_dt"), control_dt_,
                    "wheely-sim --dt " + number_text(sim.dt) + " --decimation " + std::to_string(sim.decimation));
  if (h.has("joint_names")) {
    const std::vector<std::string> names = h.strings("joint_names");
    if (names.size() != joint_names_.size())
      throw Error(h.context() + ": 'joint_names' has " + std::to_string(names.size()) + " joints, the controller's " +
                  std::to_string(joint_names_.size()));
    for (size_t k = 0; k < names.size(); ++k)
      if (names[k] != joint_names_[k])
        throw Error(h.context() + ": 'joint_names' element " + std::to_string(k) + " is '" + shown(names[k]) +
                    "', the controller's '" + joint_names_[k] + "': expected its joints in its order");
  }
  if (h.has("default_joint_pos")) {
    double pos[task::kActionSize];
    h.numbers_into("default_joint_pos", task::kActionSize, pos);
    for (int k = 0; k < task::kActionSize; ++k)
      if (differs(pos[k], default_pos_[k]))
        setting_differs(h, "default_joint_pos[" + std::to_string(k) + "]", pos[k], default_pos_[k],
                        "the controller's robot is its policy's URDF");
  }
  if (h.has("goal")) {
    h.map("goal").numbers_into("center", 3, goal_.data());
    has_goal_ = true;
  }
  if (h.has("control")) {
    const io::Fields control = h.map("control");
    for (const ControlKey& k : kControlKeys) {
      if (!control.has(k.key)) continue;
      const double have = control.number(k.key), want = sim.*k.field;
      if (differs(have, want))
        setting_differs(h, std::string("control.") + k.key, have, want,
                        *k.flag ? std::string("wheely-sim ") + k.flag + " " + number_text(want) : "");
    }
  }
}

void LockstepController::read_observation(const io::Fields& r) {
  if (r.has("obs")) {
    r.numbers_into("obs", task::kObsSize, obs_in_.data());
    for (int i = 0; i < task::kObsSize; ++i) obs_[i] = static_cast<float>(obs_in_[i]);
    return;
  }
  for (const char* key : kSensorKeys)
    if (!r.has(key))
      r.fail(key, "to be present: an observation record holds 'obs' (the 52 observations) or the sensors "
                  "imu_ang_vel, projected_gravity, joint_pos and joint_vel with the commands (docs/formats.md)");
  r.numbers_into("imu_ang_vel", 3, ang_vel_.data());
  r.numbers_into("projected_gravity", 3, gravity_.data());
  r.numbers_into("joint_pos", task::kActionSize, joint_pos_.data());
  r.numbers_into("joint_vel", task::kActionSize, joint_vel_.data());
  double distance = 0, heading = 0;
  if (r.has("goal_distance") || r.has("heading_error") || !has_goal_) {
    for (const char* key : {"goal_distance", "heading_error"})
      if (!r.has(key))
        r.fail(key, "to be present beside the sensors: the task's commands goal_distance and heading_error, or "
                    "the base pose base_pos and base_quat under a header with the goal (wheely-sim on a terrain)");
    distance = r.number("goal_distance");
    if (distance < 0) r.fail("goal_distance", "a planar distance in metres, 0 or more");
    heading = r.number("heading_error");
    if (!(std::fabs(heading) <= kPi)) r.fail("heading_error", "radians from -pi to pi");
  } else {
    // The commands as the task makes them, from the base pose and the header's goal.
    r.numbers_into("base_pos", 3, base_pos_.data());
    r.numbers_into("base_quat", 4, base_quat_.data());
    distance = task::goal_distance(goal_, base_pos_);
    heading = task::heading_error(goal_, base_pos_, base_quat_);
  }
  task::Sensors s;
  s.imu_ang_vel = ang_vel_.data();
  s.projected_gravity = gravity_.data();
  s.joint_pos = joint_pos_.data();
  s.joint_vel = joint_vel_.data();
  // Clean: the sensors' own noise is the robot's; the task's noise is only ever added in training.
  task::write_observation(controller_.setup().task, s, default_pos_.data(), last_action_.data(), distance, heading,
                          nullptr, obs_.data());
}

bool LockstepController::answer(const io::Fields& r, double* action) {
  if (const msgpack::object* b = r.find("blown_up")) {
    if (b->type != msgpack::type::BOOLEAN) r.fail("blown_up", "a boolean");
    if (b->via.boolean) return false;
  }
  bool start = !started_;
  if (r.has("reset")) start = r.boolean("reset") || start;
  if (r.has("step")) start = r.integer("step") == 0 || start;
  if (start) {
    controller_.reset();
    last_action_.fill(0.0);
    steps_ = 0;
    started_ = true;
  }
  read_observation(r);
  const double t = r.has("t") ? r.number("t") : static_cast<double>(steps_) * control_dt_;
  float out[task::kActionSize];
  controller_.act(obs_.data(), t, out);
  for (int k = 0; k < task::kActionSize; ++k)
    action[k] = last_action_[k] = std::clamp(static_cast<double>(out[k]), -action_clip_, action_clip_);
  ++steps_;
  return true;
}

long long run_controller_io(control::Controller& c, const std::string& input, const io::OutputOptions& output,
                            const io::Map& args, const std::string& producer) {
  LockstepController lockstep(c);
  // A reader that goes away is reported (or taken as the end of the run), not a silent death by SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  io::WriterOptions wo;
  wo.json = output.json;
  wo.direct = true;
  io::Writer writer(output.output, wo);
  const control::Setup& setup = c.setup();
  const robot::JointMap map = robot::joint_map(*setup.model);
  io::StreamHeader h;
  h.format = io::kActionsFormat;
  h.version_major = io::kActionsMajor;
  h.version_minor = kActionsMinor;
  h.producer = producer;
  h.args = header_args(args);
  h.extra.put("controller", c.name()).put("controller_settings", c.describe());
  h.extra.put("joint_names", map.names).put("default_joint_pos", map.default_pos);
  h.extra.put("control_dt", setup.sim.control_dt());
  io::Map control;
  for (const ControlKey& k : kControlKeys) control.put(k.key, setup.sim.*k.field);
  h.extra.put("control", control);
  h.extra.put("observation_layout", task::to_map(task::observation_layout(setup.task)));
  const std::string out_name = output.output == "-" ? "<stdout>" : output.output;
  try {
    writer.write_header(h);
  } catch (const BrokenPipe&) {
    throw Error(out_name + ": the reader closed the action stream before its header");
  }

  io::ActionInput in(input, {io::kObservationsFormat, io::kTrajectoryFormat});
  lockstep.read_header(in.header());
  io::Map record;
  std::array<double, task::kActionSize> action{};
  long long answered = 0;
  while (const io::Fields* r = in.next()) {
    if (!lockstep.answer(*r, action.data())) continue;
    record.clear();
    record.put("action", action);
    try {
      writer.write(record);
    } catch (const BrokenPipe&) {
      // The peer left after its last record (wheely-sim's --duration ran out): the input ends too, at once.
      if (in.ends_within(kPeerExitMs)) return answered;
      throw Error(out_name + ": the reader closed the action stream while " + io::display_name(input) +
                  " goes on (record " + std::to_string(answered + 1) + " answered into a closed pipe)");
    }
    ++answered;
  }
  try {
    writer.commit();  // the action stream's end record
  } catch (const BrokenPipe&) {
    // The input has ended whole, so the peer has finished: one that exits after its last state (wheely-sim's
    // --duration) reads no more, the end record included.
  }
  return answered;
}

}  // namespace wh::eval
