// The joints' motors: reading joint states from ODE, the implicit PD rows, and the effort and speed limits.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <ode/ode.h>

#include "core/error.hpp"
#include "sim/ode_pose.hpp"
#include "sim/ode_runtime.hpp"
#include "sim/world.hpp"
#include "sim/world_internal.hpp"

namespace wh::sim {

using robot::Transform;
using robot::Vec3;

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

}  // namespace

// Reads every joint's position (hinges unwrapped, so continuous joints count turns) and velocity from ODE.
void World::read_joints() {
  for (size_t j = 0; j < motors_.size(); ++j) {
    Motor& mo = motors_[j];
    if (mo.prismatic) {
      q_model_[j] = dJointGetSliderPosition(mo.joint);
      qd_model_[j] = dJointGetSliderPositionRate(mo.joint);
    } else {
      const double a = dJointGetHingeAngle(mo.joint);
      q_model_[j] += std::remainder(a - mo.wrapped, kTwoPi);
      mo.wrapped = a;
      qd_model_[j] = dJointGetHingeAngleRate(mo.joint);
    }
  }
  for (size_t k = 0; k < map_.size(); ++k) {
    q_[k] = q_model_[map_.model_joint[k]];
    qdot_[k] = qd_model_[map_.model_joint[k]];
  }
}

// Sets each joint's motor row so that its constraint force is the implicit, effort-clipped PD torque:
// ODE solves J v' = vel - CFM lambda, so with CFM = 1 / D the row's torque is lambda = D (vel - qd').
void World::apply_motors() {
  const double h = cfg_.dt;
  const bool lcp_tries_unbounded = solver_ == Solver::WorldStep && cfg_.sparse_lcp && ode::fast_lcp();
  if (errors_.delay_steps > 0) advance_delay_line();
  const double* target = motor_targets();
  for (size_t j = 0; j < motors_.size(); ++j) {
    Motor& mo = motors_[j];
    const double damping = cfg_.urdf_damping ? model_->joints[j].damping : 0.0;
    const double q = q_model_[j], qd = qd_model_[j];
    const int k = action_of_model_[j];
    double denom = 0, vel = 0;
    if (k >= 0 && mo.velocity_control) {
      // tau = Kp (w* - qd') - Kd (qd' - qd) / h - c qd'
      denom = mo.kp + mo.kd / h + damping;
      if (denom > 0) vel = (mo.kp * target[k] + mo.kd * qd / h) / denom;
    } else if (k >= 0) {
      // tau = Kp (q* - (q + h qd')) - Kd qd' - c qd'
      denom = mo.kp * h + mo.kd + damping;
      if (denom > 0) vel = mo.kp * (target[k] - q) / denom;
    } else {
      denom = damping;  // a joint the controller does not drive: only its URDF damping, if enabled
    }
    const bool on = denom > 0 && mo.effort > 0;
    double cfm = on ? 1.0 / denom : 0.0;
    // At its rated speed a motor cannot drive the joint faster: it holds that speed (within its effort).
    // (A joint held last step reads a hair under its rated speed: ODE reports the rate about the end-of-step axis,
    // the row held it about the start-of-step one. Without the tolerance it would flicker out and back, each time
    // costing a second step.)
    const double at_limit = mo.holding ? mo.max_speed * (1 - cfg_.held_read_tolerance) : mo.max_speed;
    mo.holding = on && k >= 0 && mo.max_speed > 0 && std::abs(qd) >= at_limit && (vel - qd) * qd > 0;
    // Held on only by that tolerance: checked after the step (fix_motors), as a guess.
    mo.predicted = mo.holding && std::abs(qd) < mo.max_speed;
    mo.pd_vel = vel;
    mo.pd_gain = denom;
    if (mo.holding) {
      vel = std::copysign(mo.max_speed, qd);
      cfm = 0;
    }
    if (!on) mo.holding = true;  // nothing to hold: a passive joint is never switched
    // A motor well inside its effort last step is solved as an unbounded row (part of the solver's direct
    // factorisation, much cheaper than a bounded one); the step is redone bounded if it overshoots the effort.
    // (Our LCP driver, ode_lcp.cpp, does this itself inside one solve, so with it every motor row keeps its bound.)
    mo.unbounded = on && cfg_.unbounded_motors && !lcp_tries_unbounded && !mo.holding &&
                   std::abs(tau_model_[j]) < 0.7 * mo.effort;
    const double fmax = !on ? 0.0 : mo.unbounded ? dInfinity : mo.effort;
    if (mo.prismatic) {
      dJointSetLMotorParam(mo.motor, dParamVel, vel);
      dJointSetLMotorParam(mo.motor, dParamCFM, cfm);
      dJointSetLMotorParam(mo.motor, dParamFMax, fmax);
    } else {
      dJointSetAMotorParam(mo.motor, dParamVel, vel);
      dJointSetAMotorParam(mo.motor, dParamCFM, cfm);
      dJointSetAMotorParam(mo.motor, dParamFMax, fmax);
    }
    dVector3 ax;
    if (mo.prismatic) dJointGetSliderAxis(mo.joint, ax);
    else dJointGetHingeAxis(mo.joint, ax);
    axis_[j] = {ax[0], ax[1], ax[2]};
  }
}

// The delay line moves one physics step on: this step's command goes in, the one `delay_steps` older comes out.
void World::advance_delay_line() {
  const size_t na = map_.size(), slots = static_cast<size_t>(errors_.delay_steps) + 1;
  std::copy(target_.begin(), target_.end(), delay_line_.begin() + static_cast<std::ptrdiff_t>(delay_head_ * na));
  delay_head_ = (delay_head_ + 1) % slots;
}

// After a step: bounds every unbounded motor that exceeded its effort, and switches every motor that drove its
// joint past its rated speed to holding that speed. True if anything changed (the step must be redone).
bool World::fix_motors() {
  bool any = false;
  for (size_t j = 0; j < motors_.size(); ++j) {
    Motor& mo = motors_[j];
    const auto* fb = reinterpret_cast<const dJointFeedback*>(motor_feedback_[j].data());
    const double tau = mo.prismatic ? dot3(fb->f1, axis_[j].data()) : dot3(fb->t1, axis_[j].data());
    if (mo.predicted) {
      // Holding was a guess: right if the PD at the rated speed (clipped to its effort) pushes outward, and at least
      // as hard as holding took, so that the PD alone would have driven the joint past its rated speed (and been
      // switched to holding after); else this step is the PD's.
      mo.predicted = false;
      const double s = mo.pd_vel > 0 ? 1.0 : -1.0;
      const double pd = std::clamp(mo.pd_gain * (mo.pd_vel - s * mo.max_speed), -mo.effort, mo.effort);
      if (!(s * pd > 0 && s * pd >= s * tau)) {
        mo.holding = false;
        if (mo.prismatic) {
          dJointSetLMotorParam(mo.motor, dParamVel, mo.pd_vel);
          dJointSetLMotorParam(mo.motor, dParamCFM, 1.0 / mo.pd_gain);
        } else {
          dJointSetAMotorParam(mo.motor, dParamVel, mo.pd_vel);
          dJointSetAMotorParam(mo.motor, dParamCFM, 1.0 / mo.pd_gain);
        }
        any = true;
      }
      continue;
    }
    if (mo.unbounded && std::abs(tau) > mo.effort) {
      mo.unbounded = false;
      if (mo.prismatic) dJointSetLMotorParam(mo.motor, dParamFMax, mo.effort);
      else dJointSetAMotorParam(mo.motor, dParamFMax, mo.effort);
      any = true;
    }
    if (mo.max_speed <= 0 || mo.holding) continue;
    const double qd = mo.prismatic ? dJointGetSliderPositionRate(mo.joint) : dJointGetHingeAngleRate(mo.joint);
    if (std::abs(qd) <= mo.max_speed * (1 + 1e-9) || tau * qd <= 0) continue;
    mo.holding = true;
    mo.unbounded = false;
    const double vel = std::copysign(mo.max_speed, qd);
    if (mo.prismatic) {
      dJointSetLMotorParam(mo.motor, dParamVel, vel);
      dJointSetLMotorParam(mo.motor, dParamCFM, 0);
      dJointSetLMotorParam(mo.motor, dParamFMax, mo.effort);
    } else {
      dJointSetAMotorParam(mo.motor, dParamVel, vel);
      dJointSetAMotorParam(mo.motor, dParamCFM, 0);
      dJointSetAMotorParam(mo.motor, dParamFMax, mo.effort);
    }
    any = true;
  }
  return any;
}

}  // namespace wh::sim
