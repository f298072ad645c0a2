// wheely.trajectory streams: the header a world gives, and one state record per control step.
#include "sim/trajectory.hpp"

namespace wh::sim {

io::Map trajectory_header(const World& world) {
  const robot::Model& m = world.model();
  const SimConfig& c = world.config();
  io::Map h;
  h.put("robot", m.path);
  h.put("robot_name", m.name);
  h.put("robot_mass", m.total_mass());
  h.put("joint_names", world.joint_map().names);
  std::vector<std::string> bodies;
  for (const robot::Body& b : m.bodies) bodies.push_back(b.name);
  h.put("body_names", bodies);
  std::vector<std::string> control;
  for (size_t k = 0; k < world.action_size(); ++k)
    control.push_back(world.joint_map().velocity_control[k] ? "velocity" : "position");
  h.put("joint_control", control);
  h.put("default_joint_pos", world.joint_map().default_pos);
  h.put("dt", c.dt);
  h.put("decimation", c.decimation);
  h.put("control_dt", c.control_dt());
  h.put("solver", solver_name(world.solver()));
  h.put("friction", world.friction());
  io::Map gains;
  gains.put("leg_kp", c.leg_kp).put("leg_kd", c.leg_kd).put("leg_action_scale", c.leg_action_scale);
  gains.put("wheel_kp", c.wheel_kp).put("wheel_kd", c.wheel_kd).put("wheel_action_scale", c.wheel_action_scale);
  gains.put("action_clip", c.action_clip);
  h.put("control", gains);
  return h;
}

io::Map state_record(const World& world, const StepLabels& labels, const double* action) {
  const State& s = world.state();
  io::Map r;
  r.put("t", s.t).put("step", s.step).put("episode", labels.episode);
  r.put("terrain", labels.terrain).put("level", labels.level).put("tile", labels.tile);
  r.put("base_pos", s.base_pos).put("base_quat", s.base_quat);
  r.put("base_lin_vel", s.base_lin_vel).put("base_ang_vel", s.base_ang_vel);
  r.put("base_lin_vel_body", s.base_lin_vel_body).put("base_ang_vel_body", s.base_ang_vel_body);
  r.put("imu_ang_vel", s.imu_ang_vel).put("projected_gravity", s.projected_gravity).put("imu_lin_acc", s.imu_lin_acc);
  r.put("joint_pos", s.joint_pos).put("joint_vel", s.joint_vel).put("joint_torque", s.joint_torque);
  r.put("joint_target", s.joint_target);
  r.put("power", s.power).put("energy", s.energy);
  std::vector<bool> touch(s.body_contact.begin(), s.body_contact.end());
  r.put("body_contact", touch).put("contact_force", s.contact_force).put("ground_force", s.ground_force);
  r.put("contacts", s.contacts).put("self_contacts", s.self_contacts);
  r.put("blown_up", s.blown_up);
  if (action) r.put("action", std::vector<double>(action, action + world.action_size()));
  return r;
}

}  // namespace wh::sim
