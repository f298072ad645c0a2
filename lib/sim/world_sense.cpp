// Sensing: the state the controllers and the trajectory see (base, IMU, joints, contacts), and energy terms.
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

void World::sense() {
  State& s = state_;
  dBodyID b = bodies_[base_];
  const robot::Body& body = model_->bodies[base_];
  const dReal* R = dBodyGetRotation(b);
  const dReal* pc = dBodyGetPosition(b);
  const Eigen::Matrix3d Rm = from_ode_rotation(R);
  Vec3 origin = Vec3(pc[0], pc[1], pc[2]) - Rm * body.com;
  dVector3 v;
  dBodyGetPointVel(b, origin.x(), origin.y(), origin.z(), v);
  const dReal* w = dBodyGetAngularVel(b);
  const dReal* q = dBodyGetQuaternion(b);
  Vec3 vw(v[0], v[1], v[2]), ww(w[0], w[1], w[2]);
  Vec3 vb = Rm.transpose() * vw, wb = Rm.transpose() * ww;
  Vec3 gb = Rm.transpose() * Vec3(0, 0, -1);
  const double T = cfg_.control_dt();
  const auto& pv = tally_.prev_base_vel;
  Vec3 acc = (vw - Vec3(pv[0], pv[1], pv[2])) / T + Vec3(0, 0, cfg_.gravity);
  Vec3 accb = Rm.transpose() * acc;
  for (int k = 0; k < 3; ++k) {
    s.base_pos[k] = origin[k];
    s.base_lin_vel[k] = vw[k];
    s.base_ang_vel[k] = ww[k];
    s.base_lin_vel_body[k] = vb[k];
    s.base_ang_vel_body[k] = wb[k];
    s.imu_ang_vel[k] = wb[k];
    s.projected_gravity[k] = gb[k];
    s.imu_lin_acc[k] = accb[k];
    tally_.prev_base_vel[k] = vw[k];
  }
  for (int k = 0; k < 4; ++k) s.base_quat[k] = q[k];
  const double* target = motor_targets();
  for (size_t k = 0; k < map_.size(); ++k) {
    s.joint_pos[k] = q_[k];
    s.joint_vel[k] = qdot_[k];
    s.joint_torque[k] = torque_[k];
    s.joint_target[k] = target[k];
  }
  tally_.write(s);
}

std::array<double, 3> World::com_position() const {
  Vec3 c = Vec3::Zero();
  double m = 0;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    const dReal* p = dBodyGetPosition(bodies_[i]);
    c += body_mass(i) * Vec3(p[0], p[1], p[2]);
    m += body_mass(i);
  }
  c /= m;
  return {c.x(), c.y(), c.z()};
}

double World::mechanical_energy() const {
  double e = 0;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    const robot::Body& b = model_->bodies[i];
    const dReal* p = dBodyGetPosition(bodies_[i]);
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    const dReal* w = dBodyGetAngularVel(bodies_[i]);
    const dReal* R = dBodyGetRotation(bodies_[i]);
    const Eigen::Matrix3d Rm = from_ode_rotation(R);
    Vec3 wv(w[0], w[1], w[2]);
    Vec3 wl = Rm.transpose() * wv;
    const double m = body_mass(i);
    e += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.5 * wl.dot(b.inertia * wl) + m * cfg_.gravity * p[2];
  }
  return e;
}

}  // namespace wh::sim
