// The observation's element names and layout, as policy and selector files carry and compare them.
#include "task/observation.hpp"

#include <algorithm>
#include <sstream>

#include "robot/wheely.hpp"

namespace wh::task {

namespace {

// The scales in a fixed order, with their names, so maps and comparisons walk one list.
std::vector<std::pair<const char*, double ObsLayout::*>> scale_fields() {
  return {{"ang_vel", &ObsLayout::scale_ang_vel}, {"gravity", &ObsLayout::scale_gravity},
          {"dof_pos", &ObsLayout::scale_dof_pos}, {"dof_vel", &ObsLayout::scale_dof_vel},
          {"heading", &ObsLayout::scale_heading}};
}

}  // namespace

const std::array<const char*, kObsSize>& observation_names() {
  static const std::array<const char*, kObsSize> names = [] {
    static std::vector<std::string> store;
    const auto& joints = robot::wheely_joint_names();
    for (const char* a : {"x", "y", "z"}) store.push_back(std::string("ang_vel_") + a);
    for (const char* a : {"x", "y", "z"}) store.push_back(std::string("gravity_") + a);
    for (int k = 0; k < kLegJoints; ++k) store.push_back(std::string("dof_pos_") + joints[k]);
    for (int k = 0; k < kActionSize; ++k) store.push_back(std::string("dof_vel_") + joints[k]);
    for (int k = 0; k < kActionSize; ++k) store.push_back(std::string("last_action_") + joints[k]);
    store.push_back("cmd_reached");
    store.push_back("cmd_heading_error");
    std::array<const char*, kObsSize> out{};
    for (int i = 0; i < kObsSize; ++i) out[i] = store[i].c_str();
    return out;
  }();
  return names;
}

ObsLayout observation_layout(const TaskConfig& c) {
  ObsLayout l;
  l.names.assign(observation_names().begin(), observation_names().end());
  l.scale_ang_vel = c.obs_scale_ang_vel;
  l.scale_gravity = c.obs_scale_gravity;
  l.scale_dof_pos = c.obs_scale_dof_pos;
  l.scale_dof_vel = c.obs_scale_dof_vel;
  l.scale_heading = c.obs_scale_heading;
  l.clip = c.obs_clip;
  return l;
}

io::Map to_map(const ObsLayout& l) {
  io::Map scales;
  for (const auto& [name, field] : scale_fields()) scales.put(name, l.*field);
  io::Map m;
  m.put("names", l.names).put("scales", scales).put("clip", l.clip);
  return m;
}

ObsLayout obs_layout_from_fields(const io::Fields& f) {
  ObsLayout l;
  const msgpack::object& names = f.get("names");
  if (names.type != msgpack::type::ARRAY) f.fail("names", "an array of observation names");
  for (uint32_t i = 0; i < names.via.array.size; ++i) {
    const msgpack::object& e = names.via.array.ptr[i];
    if (e.type != msgpack::type::STR) f.fail("names", "an array of strings");
    l.names.emplace_back(e.via.str.ptr, e.via.str.size);
  }
  const io::Fields scales = f.map("scales");
  for (const auto& [name, field] : scale_fields()) l.*field = scales.number(name);
  l.clip = f.number("clip");
  return l;
}

void write_observation(const TaskConfig& c, const Sensors& s, const double* default_pos, const double* action,
                       double goal_distance, double heading_error, Rng* noise_rng, float* o) {
  auto noise = [&](double scale) {
    if (!noise_rng) return 0.0;
    return c.noise_level * scale * (c.obs_noise_gaussian ? noise_rng->normal() : noise_rng->uniform(-1.0, 1.0));
  };
  auto put = [&](int i, double v) { o[i] = static_cast<float>(std::clamp(v, -c.obs_clip, c.obs_clip)); };
  for (int a = 0; a < 3; ++a) put(kObsAngVel + a, (s.imu_ang_vel[a] + noise(c.noise_ang_vel)) * c.obs_scale_ang_vel);
  for (int a = 0; a < 3; ++a)
    put(kObsGravity + a, (s.projected_gravity[a] + noise(c.noise_gravity)) * c.obs_scale_gravity);
  for (int k = 0; k < kLegJoints; ++k)
    put(kObsDofPos + k, (s.joint_pos[k] - default_pos[k] + noise(c.noise_dof_pos)) * c.obs_scale_dof_pos);
  for (int k = 0; k < kActionSize; ++k)
    put(kObsDofVel + k, (s.joint_vel[k] + noise(c.noise_dof_vel)) * c.obs_scale_dof_vel);
  for (int k = 0; k < kActionSize; ++k) put(kObsLastAction + k, action[k]);
  put(kObsReached, goal_distance < c.position_radius ? 1.0 : 0.0);
  put(kObsHeadingError, (heading_error + noise(c.noise_heading)) * c.obs_scale_heading);
}

std::string layout_difference(const ObsLayout& have, const ObsLayout& want) {
  std::ostringstream s;
  if (have.names.size() != want.names.size()) {
    s << have.names.size() << " observations against " << want.names.size();
    return s.str();
  }
  for (size_t i = 0; i < have.names.size(); ++i)
    if (have.names[i] != want.names[i]) {
      s << "observation " << i << " is " << have.names[i] << " against " << want.names[i];
      return s.str();
    }
  for (const auto& [name, field] : scale_fields())
    if (have.*field != want.*field) {
      s << "observation scale " << name << " " << have.*field << " against " << want.*field;
      return s.str();
    }
  if (have.clip != want.clip) s << "observation clip " << have.clip << " against " << want.clip;
  return s.str();
}

}  // namespace wh::task
