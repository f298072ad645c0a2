// Checkpointing a World: everything that carries over from one physics step to the next, in double precision.
#include <ode/ode.h>

#include <cstring>

#include "core/error.hpp"
#include "sim/world.hpp"

namespace wh::sim {

namespace {
// Doubles travel as their 8-byte patterns in a binary field: exact, and compact for the 17 bodies of Wheely.
template <typename T>
void put_raw(io::Map& m, const char* key, const std::vector<T>& v) {
  const char* p = reinterpret_cast<const char*>(v.data());
  m.put(key, std::vector<char>(p, p + v.size() * sizeof(T)));  // std::vector<char> packs as msgpack bin
}
template <typename T>
std::vector<T> get_raw(const io::Fields& f, const char* key, size_t count) {
  const msgpack::object& o = f.get(key);
  if (o.type != msgpack::type::BIN || o.via.bin.size != count * sizeof(T))
    f.fail(key, "binary data of " + std::to_string(count * sizeof(T)) + " bytes (a checkpoint of this robot)");
  std::vector<T> v(count);
  std::memcpy(v.data(), o.via.bin.ptr, o.via.bin.size);
  return v;
}
// dBodySetQuaternion normalises its argument, and a quaternion ODE has integrated is not a fixed point of that
// normalisation, so a resumed run would drift by a few ulps and then diverge. ODE's getters return pointers to
// the body's own orientation (documented as valid until the body changes), so the saved bits are written there.
void set_orientation_exactly(dBodyID b, const double* q, const double* R) {
  dQuaternion c = {q[0], q[1], q[2], q[3]};
  dBodySetQuaternion(b, c);  // flags the body's geoms as moved
  dReal* bq = const_cast<dReal*>(dBodyGetQuaternion(b));
  dReal* bR = const_cast<dReal*>(dBodyGetRotation(b));
  for (int k = 0; k < 4; ++k) bq[k] = q[k];
  for (int k = 0; k < 12; ++k) bR[k] = R[k];
}
}  // namespace

io::Map World::save_state() const {
  std::vector<double> bodies;
  for (dBodyID b : bodies_) {
    if (!b) continue;
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    bodies.insert(bodies.end(), p, p + 3);
    bodies.insert(bodies.end(), q, q + 4);
    bodies.insert(bodies.end(), v, v + 3);
    bodies.insert(bodies.end(), w, w + 3);
    const dReal* R = dBodyGetRotation(b);
    bodies.insert(bodies.end(), R, R + 12);
  }
  std::vector<double> motors;
  std::vector<uint8_t> holding;
  for (const Motor& mo : motors_) {
    motors.push_back(mo.wrapped);
    holding.push_back(mo.holding);
  }
  std::vector<double> sensed;
  const State& s = state_;
  for (const auto* a : {&s.base_pos, &s.base_lin_vel, &s.base_ang_vel, &s.base_lin_vel_body, &s.base_ang_vel_body,
                        &s.imu_ang_vel, &s.projected_gravity, &s.imu_lin_acc, &s.ground_force})
    sensed.insert(sensed.end(), a->begin(), a->end());
  sensed.insert(sensed.end(), s.base_quat.begin(), s.base_quat.end());
  sensed.insert(sensed.end(), s.contact_force.begin(), s.contact_force.end());
  sensed.push_back(s.t);
  sensed.push_back(s.power);
  sensed.push_back(s.energy);
  // The robot space's geom order decides the order of contacts, and so the solver's rounding: keep it.
  std::vector<int32_t> order;
  const int n = dSpaceGetNumGeoms(robot_space_);
  for (int i = 0; i < n; ++i) {
    dGeomID g = dSpaceGetGeom(robot_space_, i);
    for (size_t k = 0; k < geoms_.size(); ++k)
      if (geoms_[k] == g) order.push_back(static_cast<int32_t>(k));
  }
  io::Map m;
  put_raw(m, "geom_order", order);
  put_raw(m, "bodies", bodies);
  put_raw(m, "motor_wrapped", motors);
  put_raw(m, "motor_holding", holding);
  put_raw(m, "q_model", q_model_);
  put_raw(m, "qd_model", qd_model_);
  put_raw(m, "tau_model", tau_model_);
  put_raw(m, "q", q_);
  put_raw(m, "qdot", qdot_);
  put_raw(m, "torque", torque_);
  put_raw(m, "target", target_);
  put_raw(m, "sensed", sensed);
  put_raw(m, "body_contact", s.body_contact);
  put_raw(m, "prev_base_vel", std::vector<double>(tally_.prev_base_vel.begin(), tally_.prev_base_vel.end()));
  m.put("reorder_seed", reorder_seed_);
  put_raw(m, "lcp_at_bound", lcp_cache_->at_bound());
  m.put("step", s.step);
  m.put("contacts", s.contacts);
  m.put("blown_up", s.blown_up);
  m.put("friction", friction_);
  m.put("added_base_mass", added_mass_);
  if (errors_.any()) {  // absent without actuator errors, so that those checkpoints keep their bytes
    io::Map e;
    e.put("delay_steps", errors_.delay_steps).put("lag", errors_.lag);
    const std::pair<const char*, const std::vector<double>*> per_joint[] = {
        {"strength", &errors_.strength}, {"kp_scale", &errors_.kp_scale}, {"kd_scale", &errors_.kd_scale},
        {"coulomb", &errors_.coulomb}, {"viscous", &errors_.viscous}};
    for (const auto& [key, v] : per_joint)
      if (!v->empty()) put_raw(e, key, *v);
    if (errors_.delay_steps > 0) {
      const size_t line_size = static_cast<size_t>(errors_.delay_steps + 1) * map_.size();
      put_raw(e, "delay_line",
              std::vector<double>(delay_line_.begin(), delay_line_.begin() + static_cast<std::ptrdiff_t>(line_size)));
      e.put("delay_head", static_cast<uint64_t>(delay_head_));
    }
    m.put("actuator_errors", e);
  }
  return m;
}

void World::load_state(const io::Fields& f) {
  size_t nb = 0;
  for (dBodyID b : bodies_) nb += b != nullptr;
  constexpr size_t kPerBody = 25;  // position 3, quaternion 4, velocities 6, rotation matrix 12
  std::vector<double> bodies = get_raw<double>(f, "bodies", nb * kPerBody);
  size_t k = 0;
  for (dBodyID b : bodies_) {
    if (!b) continue;
    const double* x = &bodies[kPerBody * k++];
    dBodySetPosition(b, x[0], x[1], x[2]);
    set_orientation_exactly(b, x + 3, x + 13);
    dBodySetLinearVel(b, x[7], x[8], x[9]);
    dBodySetAngularVel(b, x[10], x[11], x[12]);
  }
  // Clean the space, then mark the geoms moved last-first: each moved geom goes to the front of the list.
  std::vector<int32_t> order = get_raw<int32_t>(f, "geom_order", static_cast<size_t>(dSpaceGetNumGeoms(robot_space_)));
  dSpaceClean(robot_space_);
  for (size_t i = order.size(); i-- > 0;) {
    if (order[i] < 0 || static_cast<size_t>(order[i]) >= geoms_.size()) f.fail("geom_order", "indices of this robot's geoms");
    dGeomMoved(geoms_[order[i]]);
  }
  std::vector<double> wrapped = get_raw<double>(f, "motor_wrapped", motors_.size());
  std::vector<uint8_t> holding = get_raw<uint8_t>(f, "motor_holding", motors_.size());
  for (size_t j = 0; j < motors_.size(); ++j) {
    motors_[j].wrapped = wrapped[j];
    motors_[j].holding = holding[j] != 0;
  }
  q_model_ = get_raw<double>(f, "q_model", q_model_.size());
  qd_model_ = get_raw<double>(f, "qd_model", qd_model_.size());
  tau_model_ = get_raw<double>(f, "tau_model", tau_model_.size());
  q_ = get_raw<double>(f, "q", q_.size());
  qdot_ = get_raw<double>(f, "qdot", qdot_.size());
  torque_ = get_raw<double>(f, "torque", torque_.size());
  target_ = get_raw<double>(f, "target", target_.size());
  State& s = state_;
  std::vector<double> sensed = get_raw<double>(f, "sensed", 9 * 3 + 4 + s.contact_force.size() + 3);
  size_t i = 0;
  for (auto* a : {&s.base_pos, &s.base_lin_vel, &s.base_ang_vel, &s.base_lin_vel_body, &s.base_ang_vel_body,
                  &s.imu_ang_vel, &s.projected_gravity, &s.imu_lin_acc, &s.ground_force})
    for (double& v : *a) v = sensed[i++];
  for (double& v : s.base_quat) v = sensed[i++];
  for (double& v : s.contact_force) v = sensed[i++];
  s.t = sensed[i++];
  s.power = sensed[i++];
  s.energy = sensed[i++];
  s.body_contact = get_raw<uint8_t>(f, "body_contact", s.body_contact.size());
  std::vector<double> pv = get_raw<double>(f, "prev_base_vel", 3);
  tally_.prev_base_vel = {pv[0], pv[1], pv[2]};
  const msgpack::object& rs = f.get("reorder_seed");
  if (rs.type != msgpack::type::POSITIVE_INTEGER) f.fail("reorder_seed", "an unsigned integer");
  reorder_seed_ = rs.via.u64;
  // (Checkpoints from before our LCP driver have none: it starts from no motor at its bound.)
  if (const msgpack::object* o = f.find("lcp_at_bound"); o && o->type == msgpack::type::BIN)
    lcp_cache_->set_at_bound(get_raw<uint64_t>(f, "lcp_at_bound", o->via.bin.size / sizeof(uint64_t)));
  else
    lcp_cache_->clear_at_bound();
  s.step = f.integer("step");
  s.contacts = static_cast<int>(f.integer("contacts"));
  s.blown_up = f.boolean("blown_up");
  set_friction(f.number("friction"));
  set_added_base_mass(f.number("added_base_mass"));
  if (f.has("actuator_errors")) {
    const io::Fields ef = f.map("actuator_errors");
    ActuatorErrors e;
    const int64_t delay = ef.integer("delay_steps");
    if (delay < 0 || delay > kMaxActionDelaySteps)
      ef.fail("delay_steps", "0 to " + std::to_string(kMaxActionDelaySteps));
    e.delay_steps = static_cast<int>(delay);
    e.lag = ef.number("lag");
    const std::pair<const char*, std::vector<double>*> per_joint[] = {
        {"strength", &e.strength}, {"kp_scale", &e.kp_scale}, {"kd_scale", &e.kd_scale}, {"coulomb", &e.coulomb},
        {"viscous", &e.viscous}};
    for (const auto& [key, v] : per_joint)
      if (ef.has(key)) *v = get_raw<double>(ef, key, map_.size());
    try {
      set_actuator_errors(e);
    } catch (const UsageError& x) {
      f.fail("actuator_errors", std::string("errors a world takes (") + x.what() + ")");
    }
    if (e.delay_steps > 0) {
      const size_t line_size = static_cast<size_t>(e.delay_steps + 1) * map_.size();
      const std::vector<double> line = get_raw<double>(ef, "delay_line", line_size);
      std::copy(line.begin(), line.end(), delay_line_.begin());
      const int64_t head = ef.integer("delay_head");
      if (head < 0 || head > e.delay_steps) ef.fail("delay_head", "0 to delay_steps");
      delay_head_ = static_cast<size_t>(head);
    }
  } else if (errors_.any()) {
    set_actuator_errors(ActuatorErrors{});
  }
  const double* target = motor_targets();
  for (size_t j = 0; j < map_.size(); ++j) {
    s.joint_pos[j] = q_[j];
    s.joint_vel[j] = qdot_[j];
    s.joint_torque[j] = torque_[j];
    s.joint_target[j] = target[j];
  }
  dJointGroupEmpty(contact_group_);
  contact_count_ = 0;
}

}  // namespace wh::sim
