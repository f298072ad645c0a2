// Stepping: one physics step with the motor-limit restep and blow-up check, and one control step of them.
#include <chrono>
#include <algorithm>
#include <cmath>

#include <ode/ode.h>

#include "core/error.hpp"
#include "sim/ode_pose.hpp"
#include "sim/ode_runtime.hpp"
#include "sim/world.hpp"
#include "sim/world_internal.hpp"

namespace wh::sim {

using robot::Transform;
using robot::Vec3;

bool World::check_finite_and_sane() {
  const double vmax2 = cfg_.max_linear_speed * cfg_.max_linear_speed;
  const double wmax2 = cfg_.max_angular_speed * cfg_.max_angular_speed;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    dBodyID b = bodies_[i];
    if (!b) continue;
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    const char* why = nullptr;
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(p[k]) || !std::isfinite(v[k]) || !std::isfinite(w[k])) why = "non-finite state";
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(q[k])) why = "non-finite state";
    if (!why && v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > vmax2) why = "linear speed over the limit";
    if (!why && w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > wmax2) why = "angular speed over the limit";
    if (why) {
      blow_up_reason_ = why;
      blow_up_body_ = static_cast<int>(i);
      return false;
    }
  }
  return true;
}

void World::physics_step() {
  if (state_.blown_up) return;
  const bool timed = cfg_.profile;
  auto t0 = timed ? Clock::now() : Clock::time_point();
  apply_motors();
  auto t1 = timed ? Clock::now() : t0;
  dJointGroupEmpty(contact_group_);
  contact_count_ = 0;
  self_contact_count_ = 0;
  dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space_), reinterpret_cast<dGeomID>(terrain_space_), this,
                 &World::near_callback);
  if (cfg_.self_collision) dSpaceCollide(robot_space_, this, &World::self_callback);
  auto t2 = timed ? Clock::now() : t1;
  for (auto& fb : motor_feedback_) fb.fill(0);
  save_bodies();
  // Step; if a motor drove its joint past its rated speed (it must hold that speed instead) or an unbounded
  // motor row went past its effort (it must be clipped), restore the bodies and step again so fixed.
  for (int pass = 0;; ++pass) {
    {
      ode::ReorderSeedScope scope(&reorder_seed_);
      ode::LcpCacheScope cache(lcp_cache_.get(), cfg_.sparse_lcp);
      ode::SharedMemoryScope memory(world_);
      if (solver_ == Solver::WorldStep) dWorldStep(world_, cfg_.dt);
      else dWorldQuickStep(world_, cfg_.dt);
    }
    if (pass == 4 || !fix_motors()) break;
    restore_bodies();
    for (auto& fb : motor_feedback_) fb.fill(0);
    ++timing_.resteps;
  }
  auto t3 = timed ? Clock::now() : t2;
  if (!check_finite_and_sane()) {
    state_.blown_up = true;
    return;
  }
  read_joints();
  // The motor row's constraint torque on the child body, about the joint axis, is the applied joint torque.
  double power = 0;
  for (size_t j = 0; j < motors_.size(); ++j) {
    const auto* fb = reinterpret_cast<const dJointFeedback*>(motor_feedback_[j].data());
    const double tau = motors_[j].prismatic ? dot3(fb->f1, axis_[j].data()) : dot3(fb->t1, axis_[j].data());
    tau_model_[j] = tau;
    power += std::abs(tau * qd_model_[j]);
  }
  for (size_t k = 0; k < map_.size(); ++k) torque_[k] = tau_model_[map_.model_joint[k]];
  tally_.add_physics_step(power);
  state_.energy += power * cfg_.dt;
  accumulate_contacts();
  ++timing_.steps;
  if (timed) {
    auto t4 = Clock::now();
    timing_.control += std::chrono::duration<double>(t1 - t0).count();
    timing_.collision += std::chrono::duration<double>(t2 - t1).count();
    timing_.solver += std::chrono::duration<double>(t3 - t2).count();
    timing_.sensing += std::chrono::duration<double>(t4 - t3).count();
  }
}

void World::save_bodies() {
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    auto& b = saved_[i];
    const dReal* p = dBodyGetPosition(bodies_[i]);
    const dReal* q = dBodyGetQuaternion(bodies_[i]);
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    const dReal* w = dBodyGetAngularVel(bodies_[i]);
    for (int k = 0; k < 3; ++k) b[k] = p[k], b[7 + k] = v[k], b[10 + k] = w[k];
    for (int k = 0; k < 4; ++k) b[3 + k] = q[k];
  }
}

void World::restore_bodies() {
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    const auto& b = saved_[i];
    dBodySetPosition(bodies_[i], b[0], b[1], b[2]);
    dQuaternion q = {b[3], b[4], b[5], b[6]};
    dBodySetQuaternion(bodies_[i], q);
    dBodySetLinearVel(bodies_[i], b[7], b[8], b[9]);
    dBodySetAngularVel(bodies_[i], b[10], b[11], b[12]);
  }
}

void World::step() {
  if (state_.blown_up) return;
  tally_.begin_step();
  for (int s = 0; s < cfg_.decimation; ++s) {
    physics_step();
    if (state_.blown_up) return;  // keep the last good state
  }
  state_.step += 1;
  state_.t = static_cast<double>(state_.step) * cfg_.control_dt();
  sense();
}

}  // namespace wh::sim
