// Choosing an engine: its name, whether this build has it, and the factory of simulators.
#include "sim/simulator.hpp"

#include <cmath>
#include <functional>
#include <map>

#include <ode/version.h>

#include "core/text.hpp"

#include "io/bad_value.hpp"
#include "sim/mujoco_settings.hpp"
#include "sim/world.hpp"
#ifdef WHEELY_MUJOCO
#include "sim/mujoco_world.hpp"
#endif

namespace wh::sim {

const char* engine_name(Engine e) { return e == Engine::Mujoco ? "mujoco" : "ode"; }

bool engine_available(Engine e) {
#ifdef WHEELY_MUJOCO
  (void)e;
  return true;
#else
  return e == Engine::Ode;
#endif
}

Engine parse_engine(const std::string& text, const std::string& key) {
  Engine e;
  if (text == "ode") e = Engine::Ode;
  else if (text == "mujoco") e = Engine::Mujoco;
  else throw BadValue(key, text, "expected ode or mujoco");
  if (!engine_available(e))
    throw BadValue(key, text, "this build has no MuJoCo (install libmujoco-dev and configure again with CMake)");
  return e;
}

namespace {

// Each setting's key, its field, and its bounds (integers are kept whole).
struct SettingField {
  double MujocoSettings::*real = nullptr;
  int MujocoSettings::*whole = nullptr;
  bool MujocoSettings::*flag = nullptr;
  double lo = 0, hi = 0;
};

const std::map<std::string, SettingField>& setting_fields() {
  static const std::map<std::string, SettingField> f = {
      {"solref-time", {&MujocoSettings::solref_time, nullptr, nullptr, 1e-4, 10}},  // MuJoCo raises it to 2 dt
      {"solref-damping", {&MujocoSettings::solref_damping, nullptr, nullptr, 0.01, 100}},
      {"solimp-min", {&MujocoSettings::solimp_min, nullptr, nullptr, 0.0001, 0.9999}},
      {"solimp-max", {&MujocoSettings::solimp_max, nullptr, nullptr, 0.0001, 0.9999}},
      {"solimp-width", {&MujocoSettings::solimp_width, nullptr, nullptr, 0, 1}},
      {"condim", {nullptr, &MujocoSettings::condim, nullptr, 1, 6}},
      {"torsional-friction", {&MujocoSettings::torsional_friction, nullptr, nullptr, 0, 1}},
      {"rolling-friction", {&MujocoSettings::rolling_friction, nullptr, nullptr, 0, 1}},
      {"wheel-friction", {&MujocoSettings::wheel_friction, nullptr, nullptr, 0, 10}},
      {"elliptic", {nullptr, nullptr, &MujocoSettings::elliptic, 0, 1}},
      {"pd-damper", {nullptr, nullptr, &MujocoSettings::pd_damper, 0, 1}},
      {"armature", {&MujocoSettings::armature, nullptr, nullptr, 0, 1}},
      {"damping", {&MujocoSettings::damping, nullptr, nullptr, 0, 100}},
      {"limit-solref-time", {&MujocoSettings::limit_solref_time, nullptr, nullptr, 1e-4, 10}},
      {"iterations", {nullptr, &MujocoSettings::iterations, nullptr, 1, 10000}},
      {"noslip-iterations", {nullptr, &MujocoSettings::noslip_iterations, nullptr, 0, 10000}},
  };
  return f;
}

// The items joined with `sep`.
std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : sep) + i;
  return out;
}

}  // namespace

MujocoSettings parse_mujoco_settings(const std::string& text, const std::string& key) {
  MujocoSettings s;
  if (text.empty()) return s;
  std::vector<std::string> names;
  for (const auto& [name, field] : setting_fields()) names.push_back(name);
  for (const std::string& item : split_list(text)) {
    const size_t eq = item.find('=');
    const std::string name = item.substr(0, eq == std::string::npos ? item.size() : eq);
    const auto it = setting_fields().find(name);
    if (it == setting_fields().end())
      throw BadValue(key, item, "expected KEY=VALUE with KEY one of " + join(names, ", "));
    if (eq == std::string::npos) throw BadValue(key, item, "expected KEY=VALUE");
    const std::string value = item.substr(eq + 1);
    double v = 0;
    if (!parse_finite(value, v))
      throw BadValue(key, item, "expected a number after " + name + "=");
    const SettingField& f = it->second;
    if (v < f.lo || v > f.hi || ((f.whole || f.flag) && v != std::floor(v)))
      throw BadValue(key, item,
                     "expected " + std::string(f.whole || f.flag ? "a whole number" : "a number") + " from " +
                         number_text(f.lo) + " to " + number_text(f.hi));
    if (f.real) s.*f.real = v;
    else if (f.whole) s.*f.whole = static_cast<int>(v);
    else s.*f.flag = v != 0;
  }
  if (s.solimp_max < s.solimp_min) throw BadValue(key, text, "expected solimp-min <= solimp-max");
  return s;
}

std::string mujoco_settings_text(const MujocoSettings& s) {
  const MujocoSettings d;
  std::vector<std::string> out;
  for (const auto& [name, f] : setting_fields()) {
    double v = 0, dv = 0;
    if (f.real) v = s.*f.real, dv = d.*f.real;
    else if (f.whole) v = s.*f.whole, dv = d.*f.whole;
    else v = s.*f.flag ? 1 : 0, dv = d.*f.flag ? 1 : 0;
    if (v != dv) out.push_back(name + "=" + number_text(v));
  }
  return join(out, ",");
}

std::string engine_version(Engine e) {
#ifdef WHEELY_MUJOCO
  if (e == Engine::Mujoco) return mujoco_version();
#endif
  (void)e;
  return dODE_VERSION;
}

std::unique_ptr<Simulator> make_simulator(Engine engine, std::shared_ptr<const robot::Model> model,
                                          const SimConfig& config, std::shared_ptr<const Ground> ground,
                                          uint64_t seed) {
  return make_simulator(engine, std::move(model), config, std::move(ground), seed, MujocoSettings{});
}

std::unique_ptr<Simulator> make_simulator(Engine engine, std::shared_ptr<const robot::Model> model,
                                          const SimConfig& config, std::shared_ptr<const Ground> ground,
                                          uint64_t seed, const MujocoSettings& mujoco) {
  if (engine == Engine::Ode) return std::make_unique<World>(std::move(model), config, std::move(ground), seed);
#ifdef WHEELY_MUJOCO
  (void)seed;  // MuJoCo's step has no randomness to seed
  return std::make_unique<MujocoWorld>(std::move(model), config, std::move(ground), mujoco);
#else
  (void)seed;
  (void)mujoco;
  throw UsageError("engine mujoco: this build has no MuJoCo (install libmujoco-dev and configure again with CMake)");
#endif
}

}  // namespace wh::sim
