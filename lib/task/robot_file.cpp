// Reading robot files (TOML, io/toml), checking them against their URDF,
// and applying them to the model and the settings.
#include "task/robot_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/text.hpp"
#include "io/input_file.hpp"
#include "io/toml.hpp"
#include "robot/wheely.hpp"
#include "task/observation.hpp"
#include "task/settings.hpp"

namespace wh::task {

namespace {

// The keys a robot file may hold: the numeric ones name the setting they give.
struct NumericKey {
  const char* section;
  const char* key;
  const char* setting;
};
const std::vector<NumericKey>& numeric_keys() {
  static const std::vector<NumericKey> keys{
      {"gains", "leg_kp", "leg-kp"},
      {"gains", "leg_kd", "leg-kd"},
      {"gains", "wheel_kp", "wheel-kp"},
      {"gains", "wheel_kd", "wheel-kd"},
      {"action_scales", "legs", "leg-action-scale"},
      {"action_scales", "wheels", "wheel-action-scale"},
      {"spawn", "height", "spawn-height"},
      {"observation_scales", "ang_vel", "obs-scale-ang-vel"},
      {"observation_scales", "gravity", "obs-scale-gravity"},
      {"observation_scales", "dof_pos", "obs-scale-dof-pos"},
      {"observation_scales", "dof_vel", "obs-scale-dof-vel"},
      {"observation_scales", "heading", "obs-scale-heading"},
  };
  return keys;
}

// Where a key sits in the text, "FILE:LINE: section.key", found by scanning for its line (the TOML parser keeps
// no positions); the file alone when it is not found.
class Place {
 public:
  Place(const std::string& text, std::string name) : name_(std::move(name)) {
    std::istringstream in(text);
    std::string line, section;
    for (int n = 1; std::getline(in, line); ++n) {
      const size_t a = line.find_first_not_of(" \t");
      if (a == std::string::npos || line[a] == '#') continue;
      if (line[a] == '[') {
        const size_t b = line.find(']', a);
        section = line.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
        continue;
      }
      const size_t eq = line.find('=', a);
      if (eq == std::string::npos) continue;
      std::string key = line.substr(a, eq - a);
      key.erase(key.find_last_not_of(" \t") + 1);
      const std::string full = section.empty() ? key : section + "." + key;
      lines_.emplace(full, n);
    }
  }
  // "FILE:LINE: KEY: " for messages.
  std::string at(const std::string& key) const {
    auto it = lines_.find(key);
    return name_ + (it == lines_.end() ? "" : ":" + std::to_string(it->second)) + ": " + key + ": ";
  }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::map<std::string, int> lines_;
};

double number_of(const Place& place, const std::string& key, const std::string& value) {
  double v = 0;
  if (!parse_finite(value, v)) throw Error(place.at(key) + "expected a finite number, got '" + shown(value) + "'");
  return v;
}

std::vector<double> numbers_of(const Place& place, const std::string& key, const std::vector<std::string>& in) {
  std::vector<double> out;
  for (const std::string& s : in) out.push_back(number_of(place, key, s));
  return out;
}

bool same_name(const std::string& a, const std::string& b) { return a == b; }

}  // namespace

RobotFile parse_robot_file(const std::string& text, const std::string& name, const std::string& dir) {
  RobotFile f;
  f.path = name;
  f.spec.file = name;
  f.spec.text = text;
  const Place place(text, name);
  const std::vector<io::TomlItem> items = io::parse_toml(text, name);
  std::vector<std::string> legs, wheels, pose_rad, pose_deg;
  bool have_legs = false, have_wheels = false, have_rad = false, have_deg = false, have_fall = false;
  std::set<std::string> seen;
  for (const io::TomlItem& it : items) {
    std::string section;
    for (size_t i = 0; i < it.parents.size(); ++i) section += (i ? "." : "") + it.parents[i];
    const std::string key = it.fullname();
    if (!seen.insert(key).second) throw Error(place.at(key) + "given twice");
    auto single = [&]() -> const std::string& {
      if (it.inputs.size() != 1) throw Error(place.at(key) + "expected one value, got " + std::to_string(it.inputs.size()));
      return it.inputs[0];
    };
    if (key == "urdf") {
      const std::string& u = single();
      if (u.empty()) throw Error(place.at(key) + "expected the URDF's path, relative to the robot file");
      f.urdf_path = (std::filesystem::path(dir.empty() ? "." : dir) / u).lexically_normal().string();
    } else if (key == "joints.legs") {
      legs = it.inputs, have_legs = true;
    } else if (key == "joints.wheels") {
      wheels = it.inputs, have_wheels = true;
    } else if (key == "joints.default_pose") {
      pose_rad = it.inputs, have_rad = true;
    } else if (key == "joints.default_pose_deg") {
      pose_deg = it.inputs, have_deg = true;
    } else if (key == "contacts.fall") {
      f.spec.fall_bodies = it.inputs, have_fall = true;
    } else if (section == "limits.effort" || section == "limits.velocity") {
      const double v = number_of(place, key, single());
      if (!(v > 0)) throw Error(place.at(key) + "expected a limit > 0, got " + number_text(v));
      (section == "limits.effort" ? f.effort : f.velocity).emplace_back(it.name, v);
    } else {
      const NumericKey* nk = nullptr;
      for (const NumericKey& k : numeric_keys())
        if (section == k.section && it.name == k.key) nk = &k;
      if (!nk) {
        std::string known = "urdf, joints.legs, joints.wheels, joints.default_pose, joints.default_pose_deg, contacts.fall";
        for (const NumericKey& k : numeric_keys()) known += std::string(", ") + k.section + "." + k.key;
        throw Error(place.at(key) + "unknown key: expected one of " + known + ", limits.effort.JOINT, limits.velocity.JOINT");
      }
      const double v = number_of(place, key, single());
      double lo = 0, hi = 0;
      if (!setting_range(nk->setting, lo, hi)) throw std::logic_error("robot file: no setting " + std::string(nk->setting));
      if (!(v >= lo && v <= hi))
        throw Error(place.at(key) + "expected a number in [" + number_text(lo) + ", " + number_text(hi) + "], got " +
                    number_text(v));
      f.settings.emplace_back(nk->setting, v);
    }
  }
  if (f.urdf_path.empty()) throw Error(name + ": urdf: missing: expected the URDF's path, relative to the robot file");
  if (!have_legs || legs.size() != static_cast<size_t>(kLegJoints))
    throw Error(place.at("joints.legs") + "expected the " + std::to_string(kLegJoints) +
                " leg joints in action order (FL, FR, BL, BR; each hip abduction, hip flexion, knee), got " +
                (have_legs ? std::to_string(legs.size()) : std::string("none")));
  const int nwheels = kActionSize - kLegJoints;
  if (!have_wheels || wheels.size() != static_cast<size_t>(nwheels))
    throw Error(place.at("joints.wheels") + "expected the " + std::to_string(nwheels) +
                " wheel joints in action order (FL, FR, BL, BR), got " +
                (have_wheels ? std::to_string(wheels.size()) : std::string("none")));
  f.spec.joints = legs;
  f.spec.joints.insert(f.spec.joints.end(), wheels.begin(), wheels.end());
  f.spec.legs = legs.size();
  for (size_t i = 0; i < f.spec.joints.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (same_name(f.spec.joints[i], f.spec.joints[j]))
        throw Error(place.at(i < f.spec.legs ? "joints.legs" : "joints.wheels") + "joint '" + f.spec.joints[i] +
                    "' is named twice");
  if (have_rad && have_deg)
    throw Error(place.at("joints.default_pose_deg") + "give the default pose once: default_pose (rad) or default_pose_deg");
  // Degrees are converted as d * (pi / 180), so a pose written in degrees is exactly the one computed so in code.
  constexpr double kDeg = M_PI / 180.0;
  std::vector<double> pose(f.spec.joints.size(), NAN);  // NaN: not given (0 clamped into the joint's limits)
  if (have_rad || have_deg) {
    const std::string key = have_rad ? "joints.default_pose" : "joints.default_pose_deg";
    std::vector<double> v = numbers_of(place, key, have_rad ? pose_rad : pose_deg);
    if (v.size() != legs.size() && v.size() != f.spec.joints.size())
      throw Error(place.at(key) + "expected " + std::to_string(legs.size()) + " leg angles (or " +
                  std::to_string(f.spec.joints.size()) + " with the wheels'), got " + std::to_string(v.size()));
    for (size_t k = 0; k < v.size(); ++k) pose[k] = have_deg ? v[k] * kDeg : v[k];
  }
  f.spec.default_pos = pose;
  if (!have_fall) f.spec.fall_bodies.clear();  // the base alone (robot_model adds it)
  return f;
}

RobotFile read_robot_file(const std::string& path) {
  const std::string text = io::read_whole_file(path, "the robot file");
  return parse_robot_file(text, path, std::filesystem::path(path).parent_path().string());
}

robot::Model robot_model(const RobotFile& file, robot::Model m) {
  const std::string& name = file.path;
  auto joint = [&](const std::string& j, const std::string& key) -> robot::Joint& {
    for (robot::Joint& jt : m.joints)
      if (jt.name == j) return jt;
    throw Error(name + ": " + key + ": joint '" + j + "' is not a moving joint of " + m.path);
  };
  for (const auto& [j, v] : file.effort) joint(j, "limits.effort." + j).effort = v;
  for (const auto& [j, v] : file.velocity) joint(j, "limits.velocity." + j).velocity = v;
  auto spec = std::make_shared<robot::RobotSpec>(file.spec);
  for (size_t k = 0; k < spec->joints.size(); ++k) {
    const bool leg = k < spec->legs;
    const std::string key = leg ? "joints.legs" : "joints.wheels";
    robot::Joint& j = joint(spec->joints[k], key);
    if (leg && j.type == robot::JointType::Continuous)
      throw Error(name + ": " + key + ": joint '" + j.name + "' is continuous: expected a revolute or prismatic leg joint");
    if (!leg && j.type != robot::JointType::Continuous)
      throw Error(name + ": " + key + ": joint '" + j.name + "' is " + robot::joint_type_name(j.type) +
                  ": expected a continuous wheel joint");
    double& q = spec->default_pos[k];
    if (std::isnan(q)) q = j.limited ? std::clamp(0.0, j.lower, j.upper) : 0.0;
    else if (j.limited && (q < j.lower || q > j.upper))
      throw Error(name + ": joints.default_pose: " + j.name + " at " + number_text(q) + " rad is outside its limits [" +
                  number_text(j.lower) + ", " + number_text(j.upper) + "]");
  }
  std::vector<std::string> fall = {m.bodies.empty() ? std::string() : m.bodies[0].name};
  for (const std::string& b : spec->fall_bodies) {
    if (m.frame_index(b) < 0) throw Error(name + ": contacts.fall: '" + b + "' is not a link of " + m.path);
    if (std::find(fall.begin(), fall.end(), b) == fall.end()) fall.push_back(b);
  }
  spec->fall_bodies = fall;
  m.spec = std::move(spec);
  return m;
}

robot::Model load_robot(const std::string& path, const robot::LoadOptions& options) {
  if (std::filesystem::path(path).extension() == ".urdf") return robot::load_urdf(path, options);
  const RobotFile file = read_robot_file(path);
  return robot_model(file, robot::load_urdf(file.urdf_path, options));
}

ContactRoles contact_roles(const robot::Model& m) {
  ContactRoles r;
  const size_t base = m.fixed_base() ? 1 : 0;
  if (m.spec) {
    const robot::JointMap map = robot::joint_map(m);
    std::vector<bool> fall(m.bodies.size(), false), wheel(m.bodies.size(), false);
    for (const std::string& link : m.spec->fall_bodies) fall[static_cast<size_t>(m.frames[m.frame_index(link)].body)] = true;
    fall[base] = true;
    for (size_t k = m.spec->legs; k < map.size(); ++k) wheel[static_cast<size_t>(m.joints[map.model_joint[k]].child)] = true;
    for (size_t b = 0; b < m.bodies.size(); ++b) {
      if (fall[b]) r.fall.push_back(static_cast<int>(b));
      else if (!wheel[b]) r.penalised.push_back(static_cast<int>(b));
    }
    return r;
  }
  auto ends_with = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  for (size_t b = 0; b < m.bodies.size(); ++b) {
    const std::string& n = m.bodies[b].name;
    if (b == base || ends_with(n, "upper_leg")) r.fall.push_back(static_cast<int>(b));
    else if (!ends_with(n, "wheel")) r.penalised.push_back(static_cast<int>(b));
  }
  return r;
}

bool same_drive(const robot::Model& a, const robot::Model& b) {
  const robot::JointMap ma = robot::joint_map(a), mb = robot::joint_map(b);
  return ma.model_joint == mb.model_joint && ma.default_pos == mb.default_pos &&
         ma.velocity_control == mb.velocity_control && contact_roles(a) == contact_roles(b);
}

namespace {
std::vector<std::pair<std::string, double>> apply_settings(const RobotFile& file, sim::SimConfig& sim, TaskConfig* task,
                                                           const SettingGiven& given) {
  std::vector<std::pair<std::string, double>> changed;
  for (const auto& [setting, value] : file.settings) {
    if (given && given(setting)) continue;  // given on the command line or in --config: it wins
    if (set_setting(setting, value, sim, task) != value) changed.emplace_back(setting, value);
  }
  return changed;
}
}  // namespace

std::vector<std::pair<std::string, double>> apply_robot_settings(const robot::Model& model, sim::SimConfig& sim,
                                                                 TaskConfig* task, const SettingGiven& given) {
  if (!model.spec) return {};
  return apply_settings(parse_robot_file(model.spec->text, model.spec->file, ""), sim, task, given);
}

std::vector<std::pair<std::string, double>> apply_robot_settings(const std::string& robot_path, sim::SimConfig& sim,
                                                                 TaskConfig* task, const SettingGiven& given) {
  if (std::filesystem::path(robot_path).extension() == ".urdf") return {};
  return apply_settings(read_robot_file(robot_path), sim, task, given);
}

}  // namespace wh::task
