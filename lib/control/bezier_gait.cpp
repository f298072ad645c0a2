// The open-loop Bezier-curve gait (the paper's previous controller): swing curves, stance lines, inverse kinematics.
#include "control/bezier_gait.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "robot/wheely.hpp"
#include "task/observation.hpp"

namespace wh::control {

namespace {
// cmd_heading_error, the last blind observation (task::observation_names).
constexpr int kHeadingObs = task::kObsHeadingError;
}  // namespace

void GaitConfig::validate() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw UsageError(std::string("gait setting out of range: ") + what);
  };
  need(std::isfinite(step_length) && std::fabs(step_length) <= 0.2, "step length must be within +-0.2 m");
  need(std::isfinite(step_height) && step_height >= 0 && step_height <= 0.15, "step height must be in [0, 0.15] m");
  need(std::isfinite(period) && period >= 0.1 && period <= 20, "period must be in [0.1, 20] s");
  need(std::isfinite(overshoot) && overshoot >= 0 && overshoot <= 0.1, "overshoot must be in [0, 0.1] m");
  need(duty > 0 && duty < 1, "duty factor must be in (0, 1)");
  need(std::isfinite(stance_height) && stance_height <= 0.3, "stance height must be at most 0.3 m (< 0: default pose)");
  need(std::isfinite(settle_time) && settle_time >= 0, "settle time must be >= 0");
  need(std::isfinite(ramp_time) && ramp_time >= 0, "ramp time must be >= 0");
  need(std::isfinite(steer_gain) && steer_gain >= 0 && steer_gain <= 100, "steer gain must be in [0, 100]");
}

std::array<double, 2> bezier(const SwingCurve& control, double s) {
  SwingCurve p = control;
  for (int level = kSwingPoints - 1; level > 0; --level)
    for (int i = 0; i < level; ++i)
      for (int d = 0; d < 2; ++d) p[i][d] = (1 - s) * p[i][d] + s * p[i + 1][d];
  return p[0];
}

SwingCurve swing_curve(double length, double height, double overshoot) {
  const double half = 0.5 * length, out = half + overshoot;
  // Heights 0, a, b, b, b, a, 0 with a = 0.4 b: at s = 1/2 the degree-6 Bernstein weights (1 6 15 20 15 6 1) / 64
  // give (12 a + 50 b) / 64, which must equal the apex height.
  const double b = height * 64.0 / (12.0 * 0.4 + 50.0), a = 0.4 * b;
  return {{{-half, 0.0}, {-out, a}, {-out, b}, {0.0, b}, {out, b}, {out, a}, {half, 0.0}}};
}

std::array<double, 2> foot_offset(double phase, double length, double height, double overshoot, double duty) {
  if (phase < duty) return {0.5 * length - length * (phase / duty), 0.0};
  return bezier(swing_curve(length, height, overshoot), (phase - duty) / (1 - duty));
}

BezierGait::BezierGait(Setup setup, GaitConfig config) : Controller(std::move(setup)), cfg_(config) {
  cfg_.validate();
  const robot::Model& model = *setup_.model;
  for (int i = 0; i < kLegCount; ++i) legs_.emplace_back(model, i);
  const robot::JointMap map = robot::joint_map(model);
  for (int k = 0; k < 16; ++k) default_pos_[k] = map.default_pos[k];
  for (int i = 0; i < kLegCount; ++i) {
    const LegKinematics& l = legs_[i];
    const robot::Vec3 f = l.foot(l.default_hl(), l.default_k());
    nominal_[i] = {f.x(), cfg_.stance_height >= 0 ? -cfg_.stance_height : f.z()};
    double hl = 0, k = 0;
    if (!l.solve(nominal_[i][0], nominal_[i][1], hl, k))
      throw UsageError("gait: stance height " + std::to_string(-nominal_[i][1]) + " m is out of the " +
                       leg_names()[i] + " leg's reach");
  }
}

io::Map BezierGait::describe() const {
  io::Map m;
  m.put("kind", "bezier").put("step_length", cfg_.step_length).put("step_height", cfg_.step_height);
  m.put("overshoot", cfg_.overshoot).put("period", cfg_.period).put("duty", cfg_.duty);
  std::vector<double> stance;
  for (const auto& n : nominal_) stance.push_back(-n[1]);
  m.put("stance_height", stance).put("settle_time", cfg_.settle_time).put("ramp_time", cfg_.ramp_time);
  m.put("steer_gain", cfg_.steer_gain);
  m.put("nominal_speed", cfg_.step_length / (cfg_.duty * cfg_.period));
  return m;
}

std::unique_ptr<Controller> BezierGait::clone() const { return std::make_unique<BezierGait>(*this); }

double BezierGait::phase(int leg, double t) const {
  const double offset = (leg == 0 || leg == 3) ? 0.0 : 0.5;  // FL+BR, then FR+BL
  const double p = t / cfg_.period + offset;
  return p - std::floor(p);
}

void BezierGait::targets(double t, double turn, double* q) const {
  const double walk_t = t - cfg_.settle_time;
  const double ramp = walk_t <= 0 ? 0.0 : cfg_.ramp_time <= 0 ? 1.0 : std::min(1.0, walk_t / cfg_.ramp_time);
  turn = std::clamp(turn, -1.0, 1.0);
  for (int i = 0; i < kLegCount; ++i) {
    const LegKinematics& l = legs_[i];
    const bool left = i == 0 || i == 2;
    // Turning left shortens the left side's steps (down to standing still at full turn) and vice versa.
    const double side = left ? std::min(1.0, 1.0 - turn) : std::min(1.0, 1.0 + turn);
    std::array<double, 2> off{0.0, 0.0};
    if (walk_t > 0) off = foot_offset(phase(i, walk_t), cfg_.step_length * ramp * side, cfg_.step_height * ramp,
                                    cfg_.overshoot * ramp, cfg_.duty);
    double hl = 0, k = 0;
    l.solve(nominal_[i][0] + off[0], nominal_[i][1] + off[1], hl, k);
    q[l.hu_action()] = l.default_hu();
    q[l.hl_action()] = hl;
    q[l.k_action()] = k;
    q[l.wheel_action()] = 0.0;  // wheels held still: zero speed target
  }
}

void BezierGait::act(const float* obs, double t, float* action) {
  const double heading = static_cast<double>(obs[kHeadingObs]) / setup_.task.obs_scale_heading;
  targets(t, cfg_.steer_gain * heading, q_.data());
  const sim::SimConfig& c = setup_.sim;
  for (int k = 0; k < task::kLegJoints; ++k) action[k] = static_cast<float>((q_[k] - default_pos_[k]) / c.leg_action_scale);
  for (int k = task::kLegJoints; k < task::kActionSize; ++k) action[k] = static_cast<float>(q_[k] / c.wheel_action_scale);
}

}  // namespace wh::control
