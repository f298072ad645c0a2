// The simulator and task settings table, one range each, and the maps policy and checkpoint files carry.
#include "task/settings.hpp"

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/math.hpp"
#include "core/text.hpp"

namespace wh::task {

namespace {

// A row of a table: a numeric, boolean or integer setting, its range and its accessor. One table per config type,
// so flags, TOML keys, policy and checkpoint files are all checked against the same range and cannot drift apart.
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

// A setting rollout and moe-run take as well: what an evaluation may perturb.
template <typename C>
Field<C> evaluated(Field<C> f) {
  f.evaluated = true;
  return f;
}
// A perturbation added after files recorded every setting: taken by the evaluations, recorded only when set.
template <typename C>
Field<C> perturbation(Field<C> f) {
  f.evaluated = f.when_set = true;
  return f;
}

using S = sim::SimConfig;
using T = TaskConfig;

}  // namespace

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
        evaluated(flag<T>("obs-noise", "Add observation noise (uniform; Gaussian with --obs-noise-gaussian)", [](T& c) -> bool& { return c.obs_noise; })),
        perturbation(flag<T>("obs-noise-gaussian", "Gaussian observation noise, of standard deviation the noise level x the group's "
                             "noise (else uniform within that)", [](T& c) -> bool& { return c.obs_noise_gaussian; })),
        evaluated(num<T>("noise-level", 0, 100, "Noise multiplier", [](T& c) -> double& { return c.noise_level; })),
        evaluated(num<T>("noise-ang-vel", 0, 100, "Noise, rad/s", [](T& c) -> double& { return c.noise_ang_vel; })),
        evaluated(num<T>("noise-gravity", 0, 100, "Noise", [](T& c) -> double& { return c.noise_gravity; })),
        evaluated(num<T>("noise-dof-pos", 0, 100, "Noise, rad", [](T& c) -> double& { return c.noise_dof_pos; })),
        evaluated(num<T>("noise-dof-vel", 0, 100, "Noise, rad/s", [](T& c) -> double& { return c.noise_dof_vel; })),
        evaluated(num<T>("noise-heading", 0, 100, "Noise, rad", [](T& c) -> double& { return c.noise_heading; })),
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
        evaluated(flag<T>("push-robots", "Push the base at intervals", [](T& c) -> bool& { return c.push_robots; })),
        evaluated(num<T>("push-interval", 0.02, 3600, "Seconds between pushes", [](T& c) -> double& { return c.push_interval_s; })),
        evaluated(num<T>("push-max-vel", 0, 100, "Push speed bound, m/s", [](T& c) -> double& { return c.push_max_vel; })),
        perturbation(flag<T>("push-impulse", "A push adds the drawn velocity to the base's, an impulse (else sets the base's "
                             "to it, as legged_gym)", [](T& c) -> bool& { return c.push_impulse; })),
        flag<T>("random-start-time", "Stagger the first episodes", [](T& c) -> bool& { return c.random_start_time; }),
        // The hardware's errors, drawn per episode (TaskConfig::Hardware); 0: none.
        perturbation(num<T>("latency-min", 0, 0.1, "Shortest action latency drawn per episode, s (whole physics steps)",
                            [](T& c) -> double& { return c.hardware.latency_min; })),
        perturbation(num<T>("latency-max", 0, 0.1, "Longest action latency drawn per episode, s (0: none)",
                            [](T& c) -> double& { return c.hardware.latency_max; })),
        perturbation(num<T>("action-lag-max", 0, 0.95, "Each command moves the applied targets 1 - lag of the way, lag "
                            "drawn per episode up to this", [](T& c) -> double& { return c.hardware.action_lag_max; })),
        perturbation(num<T>("imu-gyro-bias", 0, 1, "Gyro bias per axis drawn per episode within +-this, rad/s",
                            [](T& c) -> double& { return c.hardware.imu_gyro_bias; })),
        perturbation(num<T>("imu-tilt-bias", 0, 0.5, "IMU mounting roll and pitch drawn per episode within +-this (turns "
                            "the gravity vector read), rad", [](T& c) -> double& { return c.hardware.imu_tilt_bias; })),
        perturbation(num<T>("motor-strength-error", 0, 0.9, "Each motor's torque and effort scaled by 1 +- up to this, "
                            "drawn per episode", [](T& c) -> double& { return c.hardware.motor_strength_error; })),
        perturbation(num<T>("kp-error", 0, 0.9, "Each motor's stiffness scaled by 1 +- up to this, drawn per episode",
                            [](T& c) -> double& { return c.hardware.kp_error; })),
        perturbation(num<T>("kd-error", 0, 0.9, "Each motor's damping scaled by 1 +- up to this, drawn per episode",
                            [](T& c) -> double& { return c.hardware.kd_error; })),
        perturbation(num<T>("joint-friction-max", 0, 10, "Each joint's Coulomb friction drawn per episode up to this, N m",
                            [](T& c) -> double& { return c.hardware.joint_friction_max; })),
        perturbation(num<T>("joint-damping-max", 0, 10, "Each joint's viscous friction drawn per episode up to this, "
                            "N m s/rad", [](T& c) -> double& { return c.hardware.joint_damping_max; })),
    };
    return v;
  }();
  return f;
}

namespace {

template <typename C>
io::Map fields_to_map(C c, const std::vector<Field<C>>& fields) {
  io::Map m;
  C defaults{};
  for (const auto& f : fields) {
    if (f.when_set && (f.num ? f.num(c) == f.num(defaults)
                             : f.integer ? f.integer(c) == f.integer(defaults) : f.flag(c) == f.flag(defaults)))
      continue;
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

}  // namespace

const Field<S>* sim_field(const std::string& name) {
  for (const auto& f : sim_fields())
    if (name == f.name) return &f;
  return nullptr;
}

const Field<T>* task_field(const std::string& name) {
  for (const auto& f : task_fields())
    if (name == f.name) return &f;
  return nullptr;
}

void copy_task_settings(const TaskConfig& from, TaskConfig& to, const std::vector<std::string>& names) {
  TaskConfig source = from;  // (the table's accessors take a config they could write)
  for (const std::string& name : names) {
    const Field<T>* f = task_field(name);
    if (!f) throw std::logic_error("copy_task_settings: no task setting '" + name + "'");
    if (f->num) f->num(to) = f->num(source);
    else if (f->integer) f->integer(to) = f->integer(source);
    else f->flag(to) = f->flag(source);
  }
}

bool setting_range(const std::string& name, double& lo, double& hi) {
  for (const auto& f : sim_fields())
    if (f.num && name == f.name) return lo = f.lo, hi = f.hi, true;
  for (const auto& f : task_fields())
    if (f.num && name == f.name) return lo = f.lo, hi = f.hi, true;
  return false;
}

void control_period_range(double& lo, double& hi) {
  const Field<S>* dt = sim_field("dt");
  const Field<S>* decimation = sim_field("decimation");
  lo = dt->lo * decimation->lo;
  hi = dt->hi * decimation->hi;
}

std::string control_period_problem(double dt) {
  double lo = 0, hi = 0;
  control_period_range(lo, hi);
  if (dt >= lo && dt <= hi) return "";
  return "a control period of " + number_text(lo) + " to " + number_text(hi) + " s (--dt times --decimation), got " +
         number_text(dt);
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
