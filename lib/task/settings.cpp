// The simulator and task settings table: flags, TOML keys and the maps policy files carry, one range each.
#include "task/settings.hpp"

#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/math.hpp"
#include "core/text.hpp"
#include "io/cli.hpp"
#include "core/error.hpp"

namespace wh::task {

namespace {

// One table per config type: name, physical range, help, and accessors, so flags, TOML keys, policy and checkpoint
// files are all checked against the same range and cannot drift apart.
template <typename C>
struct Field {
  const char* name;
  double lo, hi;  // the range every numeric value must lie in (flags and files alike)
  const char* help;
  std::function<double&(C&)> num;  // numeric fields
  std::function<bool&(C&)> flag;   // boolean fields
  std::function<int&(C&)> integer; // integer fields
};

template <typename C>
Field<C> num(const char* n, double lo, double hi, const char* h, std::function<double&(C&)> f) {
  return {n, lo, hi, h, f, nullptr, nullptr};
}
template <typename C>
Field<C> flag(const char* n, const char* h, std::function<bool&(C&)> f) { return {n, 0, 1, h, nullptr, f, nullptr}; }
template <typename C>
Field<C> integer(const char* n, double lo, double hi, const char* h, std::function<int&(C&)> f) {
  return {n, lo, hi, h, nullptr, nullptr, f};
}

using S = sim::SimConfig;
const std::vector<Field<S>>& sim_fields() {
  static const std::vector<Field<S>> f{
      num<S>("dt", 1e-05, 0.05, "Physics step, s", [](S& c) -> double& { return c.dt; }),
      integer<S>("decimation", 1, 1000, "Physics steps per control step", [](S& c) -> int& { return c.decimation; }),
      num<S>("gravity", 0, 100, "Gravity, m/s^2", [](S& c) -> double& { return c.gravity; }),
      integer<S>("quickstep-iterations", 1, 10000, "QuickStep iterations", [](S& c) -> int& { return c.quickstep_iterations; }),
      num<S>("quickstep-sor", 0.1, 1.9, "QuickStep over-relaxation", [](S& c) -> double& { return c.quickstep_sor; }),
      num<S>("erp", 0, 1, "Joint error reduction", [](S& c) -> double& { return c.erp; }),
      num<S>("cfm", 0, 1, "Joint constraint force mixing", [](S& c) -> double& { return c.cfm; }),
      num<S>("friction", 0, 10, "Ground friction coefficient", [](S& c) -> double& { return c.friction; }),
      num<S>("wheel-roll-friction", 0, 10, "Wheel friction along the rolling direction (x friction)",
             [](S& c) -> double& { return c.wheel_roll_friction; }),
      num<S>("wheel-side-friction", 0, 10, "Wheel friction along the axle (x friction)",
             [](S& c) -> double& { return c.wheel_side_friction; }),
      num<S>("contact-erp", 0, 1, "Contact error reduction", [](S& c) -> double& { return c.contact_erp; }),
      num<S>("contact-cfm", 0, 1, "Contact constraint force mixing", [](S& c) -> double& { return c.contact_cfm; }),
      num<S>("contact-layer", 0, 0.1, "Allowed penetration, m", [](S& c) -> double& { return c.contact_layer; }),
      num<S>("contact-max-correcting-vel", 0.001, 100, "Penetration correction speed cap, m/s",
             [](S& c) -> double& { return c.contact_max_correcting_vel; }),
      integer<S>("max-contacts-per-pair", 1, 8, "Contact points per geom pair", [](S& c) -> int& { return c.max_contacts_per_pair; }),
      flag<S>("self-collision", "Non-adjacent links collide with each other", [](S& c) -> bool& { return c.self_collision; }),
      flag<S>("wheel-face-contacts", "Wheels over a box's top face collide with its plane (exact there; else ODE's cylinder-box)",
              [](S& c) -> bool& { return c.wheel_face_contacts; }),
      num<S>("held-read-tolerance", 0, 0.05, "A joint held at its velocity limit stays held while it reads this fraction under it",
             [](S& c) -> double& { return c.held_read_tolerance; }),
      flag<S>("sparse-lcp", "Solve each step's LCP with our sparse driver (else libode's Dantzig driver)",
              [](S& c) -> bool& { return c.sparse_lcp; }),
      num<S>("floor-depth", -1000, 1000, "Safety plane below the lowest ground, m", [](S& c) -> double& { return c.floor_depth; }),
      num<S>("leg-kp", 0, 1e4, "Leg PD stiffness, N m/rad", [](S& c) -> double& { return c.leg_kp; }),
      num<S>("leg-kd", 0, 1000, "Leg PD damping, N m s/rad", [](S& c) -> double& { return c.leg_kd; }),
      num<S>("leg-action-scale", 0, 10, "Leg action scale, rad per unit", [](S& c) -> double& { return c.leg_action_scale; }),
      num<S>("wheel-kp", 0, 1e4, "Wheel velocity gain, N m s/rad", [](S& c) -> double& { return c.wheel_kp; }),
      num<S>("wheel-kd", 0, 1000, "Wheel velocity damping, N m s^2/rad", [](S& c) -> double& { return c.wheel_kd; }),
      num<S>("wheel-action-scale", 0, 1000, "Wheel action scale, rad/s per unit", [](S& c) -> double& { return c.wheel_action_scale; }),
      num<S>("action-clip", 0.001, 1e6, "Clip on |action| before scaling", [](S& c) -> double& { return c.action_clip; }),
      flag<S>("urdf-damping", "Add the URDF joint damping", [](S& c) -> bool& { return c.urdf_damping; }),
      num<S>("spawn-height", 0, 10, "Base above the spawn point, m", [](S& c) -> double& { return c.spawn_height; }),
      num<S>("max-linear-speed", 0.1, 1e4, "Blow-up threshold, m/s", [](S& c) -> double& { return c.max_linear_speed; }),
      num<S>("max-angular-speed", 0.1, 1e5, "Blow-up threshold, rad/s", [](S& c) -> double& { return c.max_angular_speed; }),
  };
  return f;
}

using T = TaskConfig;
const std::vector<Field<T>>& task_fields() {
  static const std::vector<Field<T>> f = [] {
    std::vector<Field<T>> v{
        num<T>("episode-length", 0.02, 3600, "Episode length, s", [](T& c) -> double& { return c.episode_length_s; }),
        num<T>("success-radius", 0.001, 100, "Success within this planar distance, m", [](T& c) -> double& { return c.success_radius; }),
        num<T>("position-radius", 0.001, 100, "Position reward within this distance, m", [](T& c) -> double& { return c.position_radius; }),
        num<T>("max-tilt", 0.01, kPi, "Tilt that ends the episode as a fall, rad", [](T& c) -> double& { return c.max_tilt; }),
        num<T>("fall-below", 0, 1000, "Depth below the lowest ground that counts as falling off, m",
               [](T& c) -> double& { return c.fall_below; }),
        num<T>("obs-scale-ang-vel", 0, 1000, "Observation scale", [](T& c) -> double& { return c.obs_scale_ang_vel; }),
        num<T>("obs-scale-gravity", 0, 1000, "Observation scale", [](T& c) -> double& { return c.obs_scale_gravity; }),
        num<T>("obs-scale-dof-pos", 0, 1000, "Observation scale", [](T& c) -> double& { return c.obs_scale_dof_pos; }),
        num<T>("obs-scale-dof-vel", 0, 1000, "Observation scale", [](T& c) -> double& { return c.obs_scale_dof_vel; }),
        num<T>("obs-scale-heading", 0, 1000, "Observation scale", [](T& c) -> double& { return c.obs_scale_heading; }),
        num<T>("obs-clip", 0.001, 1e6, "Observation clip", [](T& c) -> double& { return c.obs_clip; }),
        flag<T>("obs-noise", "Add uniform observation noise", [](T& c) -> bool& { return c.obs_noise; }),
        num<T>("noise-level", 0, 100, "Noise multiplier", [](T& c) -> double& { return c.noise_level; }),
        num<T>("noise-ang-vel", 0, 100, "Noise, rad/s", [](T& c) -> double& { return c.noise_ang_vel; }),
        num<T>("noise-gravity", 0, 100, "Noise", [](T& c) -> double& { return c.noise_gravity; }),
        num<T>("noise-dof-pos", 0, 100, "Noise, rad", [](T& c) -> double& { return c.noise_dof_pos; }),
        num<T>("noise-dof-vel", 0, 100, "Noise, rad/s", [](T& c) -> double& { return c.noise_dof_vel; }),
        num<T>("noise-heading", 0, 100, "Noise, rad", [](T& c) -> double& { return c.noise_heading; }),
        num<T>("soft-dof-pos-limit", 0.01, 1, "Fraction of the joint range free of the limit penalty",
               [](T& c) -> double& { return c.soft_dof_pos_limit; }),
        integer<T>("initial-levels", 1, 10, "Robots start spread over levels 1..N", [](T& c) -> int& { return c.initial_levels; }),
        flag<T>("curriculum", "Promote and demote robots between levels", [](T& c) -> bool& { return c.curriculum; }),
        num<T>("demote-fraction", 0, 1, "Demote below this fraction of the distance covered",
               [](T& c) -> double& { return c.demote_fraction; }),
        flag<T>("randomize-friction", "Randomise ground friction per episode", [](T& c) -> bool& { return c.randomize_friction; }),
        num<T>("friction-min", 0.01, 10, "Friction range", [](T& c) -> double& { return c.friction_min; }),
        num<T>("friction-max", 0.01, 10, "Friction range", [](T& c) -> double& { return c.friction_max; }),
        flag<T>("randomize-base-mass", "Add a random mass to the base per episode",
                [](T& c) -> bool& { return c.randomize_base_mass; }),
        num<T>("added-mass-min", 0, 100, "Added base mass range, kg", [](T& c) -> double& { return c.added_mass_min; }),
        num<T>("added-mass-max", 0, 100, "Added base mass range, kg", [](T& c) -> double& { return c.added_mass_max; }),
        flag<T>("push-robots", "Push the base at intervals", [](T& c) -> bool& { return c.push_robots; }),
        num<T>("push-interval", 0.02, 3600, "Seconds between pushes", [](T& c) -> double& { return c.push_interval_s; }),
        num<T>("push-max-vel", 0, 100, "Push speed bound, m/s", [](T& c) -> double& { return c.push_max_vel; }),
        flag<T>("random-start-time", "Stagger the first episodes", [](T& c) -> bool& { return c.random_start_time; }),
    };
    return v;
  }();
  return f;
}

std::string reward_flag(int t) {
  std::string n = std::string("reward-") + term_name(t);
  for (char& ch : n)
    if (ch == '_') ch = '-';
  return n;
}

// Reward scales: any sign, but a finite size the returns can still be added up in.
constexpr double kRewardScaleMax = 1e4;

// One field as the flag --NAME: its range checked as it is read, its help and default shown in --help.
template <typename C>
void add_option(CLI::App& app, C& c, const Field<C>& f, const char* group) {
  std::string flagname = std::string("--") + f.name;
  CLI::Option* o = nullptr;
  if (f.num) o = app.add_option(flagname, f.num(c), f.help)->check(io::finite_range(f.lo, f.hi));
  else if (f.integer) o = app.add_option(flagname, f.integer(c), f.help)->check(CLI::Range(f.lo, f.hi));
  else o = app.add_option(flagname, f.flag(c), std::string(f.help) + " (true/false)");
  o->group(group)->capture_default_str();
}

template <typename C>
void add_options(CLI::App& app, C& c, const std::vector<Field<C>>& fields, const char* group) {
  for (const auto& f : fields) add_option(app, c, f, group);
}

template <typename C>
io::Map fields_to_map(C c, const std::vector<Field<C>>& fields) {
  io::Map m;
  for (const auto& f : fields) {
    if (f.num) m.put(f.name, f.num(c));
    else if (f.integer) m.put(f.name, f.integer(c));
    else m.put(f.name, f.flag(c));
  }
  return m;
}

template <typename C>
void fields_from(C& c, const io::Fields& in, const std::vector<Field<C>>& fields) {
  for (const auto& f : fields) {
    if (!in.has(f.name)) continue;
    if (f.flag) {
      f.flag(c) = in.boolean(f.name);
      continue;
    }
    double v = f.num ? in.number(f.name) : static_cast<double>(in.integer(f.name));
    if (!(v >= f.lo && v <= f.hi))
      in.fail(f.name, (f.num ? "a number in [" : "an integer in [") + number_text(f.lo) + ", " + number_text(f.hi) +
                          "], got " + number_text(v));
    if (f.num) f.num(c) = v;
    else f.integer(c) = static_cast<int>(v);
  }
}

const Field<S>* sim_field(const std::string& name) {
  for (const auto& f : sim_fields())
    if (name == f.name) return &f;
  return nullptr;
}

}  // namespace

namespace {
// --solver: a name refused as it is read (a usage error naming the flag), so the callback cannot throw.
void add_solver_option(CLI::App& app, sim::SimConfig& c) {
  const CLI::Validator known(
      [](std::string& s) -> std::string {
        if (s == "auto" || s == "quickstep" || s == "worldstep") return "";
        return "expected auto, quickstep or worldstep, got '" + s + "'";
      },
      "auto|quickstep|worldstep");
  app.add_option_function<std::string>(
         "--solver", [&c](const std::string& s) { c.solver = sim::parse_solver(s); },
         "ODE solver: auto, quickstep or worldstep")
      ->check(known)
      ->group("Simulation")
      ->default_str(sim::solver_name(c.solver));
}
}  // namespace

void add_sim_options(CLI::App& app, sim::SimConfig& c) {
  add_options(app, c, sim_fields(), "Simulation");
  add_solver_option(app, c);
}

void add_sim_options(CLI::App& app, sim::SimConfig& c, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (name == "solver") {
      add_solver_option(app, c);
      continue;
    }
    const Field<S>* f = sim_field(name);
    if (!f) throw std::logic_error("add_sim_options: no simulation setting '" + name + "'");
    add_option(app, c, *f, "Simulation");
  }
}

void add_task_options(CLI::App& app, TaskConfig& c) {
  add_options(app, c, task_fields(), "Task");
  for (int t = 0; t < kTermCount; ++t)
    app.add_option("--" + reward_flag(t), c.scale[t], std::string("Reward scale of the ") + term_name(t) + " term")
        ->check(io::finite_range(-kRewardScaleMax, kRewardScaleMax))
        ->group("Rewards")
        ->capture_default_str();
}

bool setting_range(const std::string& name, double& lo, double& hi) {
  for (const auto& f : sim_fields())
    if (f.num && name == f.name) return lo = f.lo, hi = f.hi, true;
  for (const auto& f : task_fields())
    if (f.num && name == f.name) return lo = f.lo, hi = f.hi, true;
  return false;
}

double set_setting(const std::string& name, double value, sim::SimConfig& sim, TaskConfig* task) {
  for (const auto& f : sim_fields())
    if (f.num && name == f.name) return std::exchange(f.num(sim), value);
  for (const auto& f : task_fields())
    if (f.num && name == f.name) {
      if (!task) return value;
      return std::exchange(f.num(*task), value);
    }
  throw std::logic_error("set_setting: no numeric setting '" + name + "'");
}

io::Map to_map(const sim::SimConfig& c) {
  io::Map m = fields_to_map(c, sim_fields());
  m.put("solver", sim::solver_name(c.solver));
  return m;
}

io::Map to_map(const TaskConfig& c) {
  io::Map m = fields_to_map(c, task_fields());
  io::Map scales;
  for (int t = 0; t < kTermCount; ++t) scales.put(term_name(t), c.scale[t]);
  m.put("reward_scales", scales);
  return m;
}

sim::SimConfig sim_config_from_fields(const io::Fields& f) {
  sim::SimConfig c;
  fields_from(c, f, sim_fields());
  if (f.has("solver")) c.solver = sim::parse_solver(f.string("solver"));
  return c;
}

TaskConfig task_config_from_fields(const io::Fields& f) {
  TaskConfig c;
  fields_from(c, f, task_fields());
  if (f.has("reward_scales")) {
    io::Fields s = f.map("reward_scales");
    for (int t = 0; t < kTermCount; ++t) {
      if (!s.has(term_name(t))) continue;
      c.scale[t] = s.number(term_name(t));
      if (!(std::abs(c.scale[t]) <= kRewardScaleMax))
        s.fail(term_name(t), "a number in [" + number_text(-kRewardScaleMax) + ", " + number_text(kRewardScaleMax) +
                                 "], got " + number_text(c.scale[t]));
    }
  }
  return c;
}

}  // namespace wh::task
