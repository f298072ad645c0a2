// The MuJoCo world: the project's implicit, effort-clipped PD as joint damping and applied force, the rated-speed
// hold, contacts and sensing into sim::State, exactly as lib/sim/world*.cpp define them for ODE.
#include "sim/mujoco_world.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace wh::sim {

MujocoWorld::MujocoWorld(std::shared_ptr<const robot::Model> model, const SimConfig& config,
                         std::shared_ptr<const Ground> ground, const MujocoSettings& settings)
    : model_(std::move(model)), cfg_(config), settings_(settings), ground_(std::move(ground)) {
  cfg_.validate();
  if (!model_ || model_->bodies.empty()) throw Error("simulator: no robot model");
  if (!ground_) throw Error("simulator: no ground");
  if (model_->fixed_base()) throw Error("engine mujoco: " + model_->path + ": a fixed base is simulated in ODE only");
  if (cfg_.wheel_roll_friction != 1.0 || cfg_.wheel_side_friction != 1.0)
    throw UsageError("engine mujoco: wheel-roll-friction and wheel-side-friction other than 1 are ODE's only "
                     "(MuJoCo's friction is isotropic)");
  map_ = robot::joint_map(*model_);
  friction_ = cfg_.friction;
  const size_t na = map_.size(), nb = model_->bodies.size();
  target_.assign(na, 0);
  tally_.resize(nb);
  net_force_.assign(nb, {0, 0, 0});
  state_.joint_pos.assign(na, 0);
  state_.joint_vel.assign(na, 0);
  state_.joint_torque.assign(na, 0);
  state_.joint_target.assign(na, 0);
  state_.body_contact.assign(nb, 0);
  state_.contact_force.assign(nb, 0);
  reset(Spawn{});
}

MujocoWorld::~MujocoWorld() {
  if (data_) mj_deleteData(data_);
}

namespace {

// A held joint's row gain, N m s/rad: its armature h kHoldGain (50 kg m^2) outweighs any link, so the row pins the
// speed within the step as ODE's hard row does, and stays stable (the force is explicit, the armature implicit).
constexpr double kHoldGain = 1e4;
// The most tries of one physics step while motors change mode (ODE's world: five); the last try stands.
constexpr int kMaxPasses = 8;

// A thread's last compiled models, by what they were compiled from: an evaluation's episodes on one tile share
// one ground, and each world then copies the model (it changes its own damping, friction and mass).
struct CachedModel {
  std::weak_ptr<const Ground> ground;
  const robot::Model* robot = nullptr;
  SimConfig cfg;
  std::string settings;
  MujocoModel model;
};

// The compiled model for these inputs, from this thread's cache or compiled now.
const MujocoModel& cached_model(const std::shared_ptr<const Ground>& ground, const robot::Model& robot,
                                const SimConfig& cfg, const MujocoSettings& s) {
  thread_local std::vector<CachedModel> cache;
  const std::string text = mujoco_settings_text(s);
  for (CachedModel& c : cache)
    if (c.ground.lock() == ground && c.robot == &robot && c.cfg.dt == cfg.dt && c.cfg.gravity == cfg.gravity &&
        c.cfg.friction == cfg.friction && c.cfg.self_collision == cfg.self_collision && c.settings == text)
      return c.model;
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.push_back({ground, &robot, cfg, text, compile_mujoco(robot, *ground, cfg, s)});
  return cache.back().model;
}

}  // namespace

// Copies the robot on the current ground (compiled once a thread) and applies this world's friction and mass.
void MujocoWorld::build() {
  if (data_) mj_deleteData(data_);
  data_ = nullptr;
  mj_ = cached_model(ground_, *model_, cfg_, settings_);
  mj_.model.reset(mj_copyModel(nullptr, mj_.model.get()), mj_deleteModel);
  mjModel* m = mj_.model.get();
  data_ = mj_makeData(m);
  motors_.assign(map_.size(), Motor{});
  for (size_t k = 0; k < map_.size(); ++k) {
    const int j = map_.model_joint[k];
    const robot::Joint& jt = model_->joints[static_cast<size_t>(j)];
    Motor& mo = motors_[k];
    mo.dof = mj_.dof_of_joint[static_cast<size_t>(j)];
    mo.qpos = mj_.qpos_of_joint[static_cast<size_t>(j)];
    mo.action = static_cast<int>(k);
    mo.velocity_control = map_.velocity_control[k];
    mo.effort = jt.effort;
    mo.max_speed = cfg_.velocity_limits ? jt.velocity : 0.0;
  }
  dirty_ = false;
  const double mu = friction_, kg = added_mass_;
  set_friction(mu);
  set_added_base_mass(kg);
}

void MujocoWorld::reset(const Spawn& spawn) {
  if (dirty_) build();
  const robot::Model& m = *model_;
  const mjModel* mm = mj_.model.get();
  const size_t na = map_.size();
  if (!spawn.joint_pos.empty() && spawn.joint_pos.size() != na)
    throw UsageError("spawn joint positions: got " + std::to_string(spawn.joint_pos.size()) + ", expected " +
                     std::to_string(na));
  for (double v : spawn.ground)
    if (!std::isfinite(v)) throw UsageError("spawn point is not finite");
  if (!std::isfinite(spawn.heading)) throw UsageError("spawn heading is not finite");
  mj_resetData(mm, data_);
  for (size_t j = 0; j < m.joints.size(); ++j) {
    const robot::Joint& jt = m.joints[j];
    data_->qpos[mj_.qpos_of_joint[j]] = jt.limited ? std::clamp(0.0, jt.lower, jt.upper) : 0.0;
  }
  for (size_t k = 0; k < na; ++k) {
    const double q = spawn.joint_pos.empty() ? map_.default_pos[k] : spawn.joint_pos[k];
    if (!std::isfinite(q)) throw UsageError("spawn joint position " + map_.names[k] + " is not finite");
    data_->qpos[motors_[k].qpos] = q;
    target_[k] = map_.velocity_control[k] ? 0.0 : map_.default_pos[k];
    motors_[k].mode = Mode::Pd;
    motors_[k].held = motors_[k].predicted = false;
    motors_[k].tau = 0;
  }
  const double h = spawn.height >= 0 ? spawn.height : cfg_.spawn_height;
  double* root = data_->qpos + mj_.free_qpos;
  root[0] = spawn.ground[0];
  root[1] = spawn.ground[1];
  root[2] = spawn.ground[2] + h;
  root[3] = std::cos(spawn.heading / 2);
  root[4] = root[5] = 0;
  root[6] = std::sin(spawn.heading / 2);
  mj_forward(mm, data_);
  bad_warnings_ = data_->warning[mjWARN_BADQACC].number;
  tally_.begin_episode(state_);
  state_.t = 0;
  state_.step = 0;
  state_.energy = 0;
  state_.blown_up = false;
  sense();
}

void MujocoWorld::set_action(const double* action) {
  for (size_t k = 0; k < map_.size(); ++k) {
    double a = action[k];
    if (!std::isfinite(a)) a = 0;
    a = std::clamp(a, -cfg_.action_clip, cfg_.action_clip);
    target_[k] = map_.velocity_control[k] ? cfg_.wheel_action_scale * a
                                          : map_.default_pos[k] + cfg_.leg_action_scale * a;
  }
}

void MujocoWorld::set_targets(const double* targets) {
  for (size_t k = 0; k < map_.size(); ++k) target_[k] = std::isfinite(targets[k]) ? targets[k] : 0.0;
}

void MujocoWorld::set_friction(double mu) {
  if (!(mu >= 0) || !std::isfinite(mu)) throw UsageError("friction must be a finite number >= 0");
  friction_ = mu;
  mjModel* m = mj_.model.get();
  for (int g = 0; g < m->ngeom; ++g)
    if (mj_.robot_of_body[static_cast<size_t>(m->geom_bodyid[g])] >= 0) m->geom_friction[3 * g] = mu;
  for (int g : mj_.wheel_geoms) m->geom_friction[3 * g] = mu * settings_.wheel_friction;
}

void MujocoWorld::set_added_base_mass(double kg) {
  const robot::Body& b = model_->bodies[0];
  if (!std::isfinite(kg) || kg <= -b.mass)
    throw UsageError("added base mass must be finite and above minus the base mass");
  added_mass_ = kg;
  mjModel* m = mj_.model.get();
  // A point mass at the centre of mass: the mass grows, the inertia about the centre does not.
  m->body_mass[mj_.body_of[0]] = b.mass + kg;
  mj_setConst(m, data_);  // the subtree masses follow (it steps the data through qpos0: reset afterwards)
}

void MujocoWorld::set_actuator_errors(const ActuatorErrors& e) {
  const std::pair<const char*, bool> errors[] = {
      {"an action delay", e.delay_steps != 0}, {"an action lag", e.lag != 0},
      {"motor strength errors", !e.strength.empty()}, {"kp errors", !e.kp_scale.empty()},
      {"kd errors", !e.kd_scale.empty()}, {"joint Coulomb friction", !e.coulomb.empty()},
      {"joint viscous friction", !e.viscous.empty()}};
  for (const auto& [what, on] : errors)
    if (on) throw UsageError(std::string("the MuJoCo engine does not model ") + what + " yet");
}

void MujocoWorld::reserve_action_delay(int steps) {
  if (steps < 0 || steps > kMaxActionDelaySteps)
    throw UsageError("action delay: expected 0 to " + std::to_string(kMaxActionDelaySteps) + " physics steps");
}

void MujocoWorld::set_ground(std::shared_ptr<const Ground> ground) {
  if (!ground) throw Error("simulator: no ground");
  ground_ = std::move(ground);
  dirty_ = true;
}

void MujocoWorld::push_base(double vx, double vy) {
  if (!std::isfinite(vx) || !std::isfinite(vy)) throw UsageError("push velocity must be finite");
  const double dvx = vx - state_.base_lin_vel[0], dvy = vy - state_.base_lin_vel[1];
  // The free joint's linear velocity is every link's common part: the links keep their joint velocities.
  data_->qvel[mj_.free_dof] += dvx;
  data_->qvel[mj_.free_dof + 1] += dvy;
  tally_.shift_base_vel(dvx, dvy);
}

// Each motor's row for its mode, as ODE solves it: tau = gain (vel - qd'), implicit in the end-of-step velocity qd'.
// Written as tau = gain (vel - qd) - h gain (qd' - qd) / h, that is an explicit force and an armature h gain, so
// that MuJoCo's contact solve sees the row's resistance to a change of speed within the step as ODE's LCP does
// (a damper would enter only the implicit update after it). Legs: gain Kp h + Kd; wheels: Kp + Kd / h, an armature
// of Kd + h Kp, their Kd term the inertia it is. A motor at its effort applies the effort; one at its rated speed
// holds it with a row as stiff as ODE's cfm 0 one for any link.
void MujocoWorld::apply_modes() {
  mjModel* m = mj_.model.get();
  const double h = cfg_.dt;
  for (Motor& mo : motors_) {
    double armature = settings_.armature, damping = settings_.damping, force = 0;
    switch (mo.mode) {
      case Mode::Pd:
        if (settings_.pd_damper && !mo.velocity_control) {
          // The same row as an implicit damper: exact for the joint alone, unseen by the contact solve.
          damping += mo.gain;
          force = mo.gain * mo.vel;
        } else {
          armature += h * mo.gain;
          force = mo.gain * (mo.vel - mo.qd0);
        }
        break;
      case Mode::Upper: force = mo.effort; break;
      case Mode::Lower: force = -mo.effort; break;
      case Mode::Hold:
        armature += h * kHoldGain;
        force = kHoldGain * (mo.hold_vel - mo.qd0);
        break;
    }
    m->dof_damping[mo.dof] = damping;
    m->dof_armature[mo.dof] = armature;
    data_->qfrc_applied[mo.dof] = force;
  }
}

// After a step: the motors whose mode the step proved wrong (the PD past its effort, a bound the PD no longer
// reaches, a joint driven past its rated speed, a hold its PD would not have needed). True if any changed.
bool MujocoWorld::fix_modes(bool first_pass) {
  bool any = false;
  for (Motor& mo : motors_) {
    const double qd = data_->qvel[mo.dof];
    const double pd = mo.gain * (mo.vel - qd);  // the unclipped PD at the step's end velocity
    switch (mo.mode) {
      case Mode::Pd:
        mo.tau = pd;
        if (std::abs(pd) > mo.effort) {
          mo.mode = pd > 0 ? Mode::Upper : Mode::Lower;
          any = true;
        } else if (mo.max_speed > 0 && std::abs(qd) > mo.max_speed * (1 + 1e-9) && pd * qd > 0) {
          start_hold(mo, qd);
          any = true;
        }
        break;
      case Mode::Upper:
      case Mode::Lower: {
        const double s = mo.mode == Mode::Upper ? 1.0 : -1.0;
        mo.tau = s * mo.effort;
        // Kept at its bound last step: released on the first pass if the PD no longer reaches it (an LCP's
        // complementarity); a bound found within this step stays, so that the passes end.
        if (first_pass && s * pd < mo.effort) {
          mo.mode = Mode::Pd;
          any = true;
        } else if (mo.max_speed > 0 && std::abs(qd) > mo.max_speed * (1 + 1e-9) && s * qd > 0) {
          start_hold(mo, qd);
          any = true;
        }
        break;
      }
      case Mode::Hold: {
        const double gain = kHoldGain;
        const double hold = std::clamp(gain * (mo.hold_vel - qd), -mo.effort, mo.effort);
        mo.tau = hold;
        if (mo.predicted) {
          // As ODE: a guessed hold stands if the PD at the rated speed pushes outward at least as hard.
          mo.predicted = false;
          const double s = mo.hold_vel > 0 ? 1.0 : -1.0;
          const double at = std::clamp(mo.gain * (mo.vel - mo.hold_vel), -mo.effort, mo.effort);
          if (!(s * at > 0 && s * at >= s * hold)) {
            mo.mode = Mode::Pd;
            any = true;
          }
        } else if (std::abs(gain * (mo.hold_vel - qd)) > mo.effort) {
          mo.mode = gain * (mo.hold_vel - qd) > 0 ? Mode::Upper : Mode::Lower;
          any = true;
        }
        break;
      }
    }
  }
  return any;
}

// Switches a motor to holding its rated speed in the direction of qd.
void MujocoWorld::start_hold(Motor& mo, double qd) {
  mo.mode = Mode::Hold;
  mo.hold_vel = std::copysign(mo.max_speed, qd);
}

bool MujocoWorld::sane() {
  const mjModel* m = mj_.model.get();
  blow_up_reason_ = "MuJoCo reset: bad acceleration";
  if (data_->warning[mjWARN_BADQACC].number != bad_warnings_) return false;  // MuJoCo reset the data itself
  blow_up_reason_ = "non-finite state";
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(data_->qpos[i])) return false;
  for (int i = 0; i < m->nv; ++i)
    if (!std::isfinite(data_->qvel[i])) return false;
  const double vmax2 = cfg_.max_linear_speed * cfg_.max_linear_speed;
  const double wmax2 = cfg_.max_angular_speed * cfg_.max_angular_speed;
  for (int b = 1; b < m->nbody; ++b) {
    mjtNum v[6];
    mj_objectVelocity(m, data_, mjOBJ_BODY, b, v, 0);
    blow_up_reason_ = "angular speed over the limit";
    if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > wmax2) return false;
    blow_up_reason_ = "linear speed over the limit";
    if (v[3] * v[3] + v[4] * v[4] + v[5] * v[5] > vmax2) return false;
  }
  blow_up_reason_ = "";
  return true;
}

void MujocoWorld::physics_step() {
  if (state_.blown_up) return;
  const mjModel* m = mj_.model.get();
  const double h = cfg_.dt;
  for (Motor& mo : motors_) {
    const double q = data_->qpos[mo.qpos], qd = data_->qvel[mo.dof];
    mo.qd0 = qd;
    const double target = target_[static_cast<size_t>(mo.action)];
    const size_t joint = static_cast<size_t>(map_.model_joint[static_cast<size_t>(mo.action)]);
    const double damping = cfg_.urdf_damping ? model_->joints[joint].damping : 0.0;
    // The ODE World's motor rows (world_motors.cpp): wheels tau = Kp (w* - qd') - Kd (qd' - qd) / h,
    // legs tau = Kp (q* - (q + h qd')) - Kd qd'.
    if (mo.velocity_control) {
      mo.gain = cfg_.wheel_kp + cfg_.wheel_kd / h + damping;
      mo.vel = (cfg_.wheel_kp * target + cfg_.wheel_kd * qd / h) / mo.gain;
    } else {
      mo.gain = cfg_.leg_kp * h + cfg_.leg_kd + damping;
      mo.vel = cfg_.leg_kp * (target - q) / mo.gain;
    }
    const double at_limit = mo.held ? mo.max_speed * (1 - cfg_.held_read_tolerance) : mo.max_speed;
    const bool hold = mo.max_speed > 0 && std::abs(qd) >= at_limit && (mo.vel - qd) * qd > 0;
    mo.predicted = hold && std::abs(qd) < mo.max_speed;
    if (hold) {
      start_hold(mo, qd);
    } else if (mo.mode == Mode::Hold) {
      mo.mode = Mode::Pd;
    }
  }
  const int nq = m->nq, nv = m->nv;
  saved_.resize(static_cast<size_t>(nq + 2 * nv));
  std::copy(data_->qpos, data_->qpos + nq, saved_.begin());
  std::copy(data_->qvel, data_->qvel + nv, saved_.begin() + nq);
  std::copy(data_->qacc_warmstart, data_->qacc_warmstart + nv, saved_.begin() + nq + nv);
  const mjtNum time = data_->time;
  for (int pass = 0;; ++pass) {
    apply_modes();
    mj_step(m, data_);

    if (pass == kMaxPasses - 1 || !fix_modes(pass == 0)) break;
    std::copy(saved_.begin(), saved_.begin() + nq, data_->qpos);
    std::copy(saved_.begin() + nq, saved_.begin() + nq + nv, data_->qvel);
    std::copy(saved_.begin() + nq + nv, saved_.end(), data_->qacc_warmstart);
    data_->time = time;
    ++resteps_;
  }
  if (!sane()) {
    state_.blown_up = true;
    return;
  }
  double power = 0;
  for (Motor& mo : motors_) {
    mo.held = mo.mode == Mode::Hold;
    power += std::abs(mo.tau * data_->qvel[mo.dof]);
  }
  tally_.add_physics_step(power);
  state_.energy += power * h;
  accumulate_contacts();
}

// Ground contacts of the last physics step: per body the net force and a touch flag, and the counts.
void MujocoWorld::accumulate_contacts() {
  const mjModel* m = mj_.model.get();
  for (auto& f : net_force_) f = {0, 0, 0};
  int ground = 0, self = 0;
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    const int b1 = mj_.robot_of_body[static_cast<size_t>(m->geom_bodyid[c.geom1])];
    const int b2 = mj_.robot_of_body[static_cast<size_t>(m->geom_bodyid[c.geom2])];
    if (b1 >= 0 && b2 >= 0) {
      ++self;
      continue;
    }
    if (b1 < 0 && b2 < 0) continue;
    ++ground;
    mjtNum f[6];
    mj_contactForce(m, data_, i, f);
    // The contact frame's rows are the normal (from geom1 to geom2) and the two tangents; f acts on geom2.
    const double s = b2 >= 0 ? 1.0 : -1.0;
    const int b = b2 >= 0 ? b2 : b1;
    for (int k = 0; k < 3; ++k)
      net_force_[static_cast<size_t>(b)][k] += s * (f[0] * c.frame[k] + f[1] * c.frame[3 + k] + f[2] * c.frame[6 + k]);
    tally_.touched[static_cast<size_t>(b)] = 1;
  }
  state_.ground_force = {0, 0, 0};
  for (size_t b = 0; b < net_force_.size(); ++b) {
    const auto& f = net_force_[b];
    state_.contact_force[b] = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; ++k) state_.ground_force[k] += f[k];
  }
  state_.contacts = ground;
  state_.self_contacts = self;
}

void MujocoWorld::step() {
  if (state_.blown_up) return;
  tally_.begin_step();
  for (int s = 0; s < cfg_.decimation; ++s) {
    physics_step();
    if (state_.blown_up) return;
  }
  state_.step += 1;
  state_.t = static_cast<double>(state_.step) * cfg_.control_dt();
  sense();
}

void MujocoWorld::sense() {
  State& s = state_;
  const double* p = data_->qpos + mj_.free_qpos;
  const double* v = data_->qvel + mj_.free_dof;  // linear: the base frame origin's, world; angular: base frame
  double R[9];  // base frame to world, row-major, from the stepped quaternion (xmat is the step's start)
  mju_quat2Mat(R, p + 3);
  const double T = cfg_.control_dt();
  double acc[3];
  for (int k = 0; k < 3; ++k) acc[k] = (v[k] - tally_.prev_base_vel[k]) / T + (k == 2 ? cfg_.gravity : 0.0);
  for (int k = 0; k < 3; ++k) {
    s.base_pos[k] = p[k];
    s.base_lin_vel[k] = v[k];
    s.base_ang_vel[k] = R[3 * k] * v[3] + R[3 * k + 1] * v[4] + R[3 * k + 2] * v[5];
    s.base_lin_vel_body[k] = R[k] * v[0] + R[3 + k] * v[1] + R[6 + k] * v[2];
    s.base_ang_vel_body[k] = v[3 + k];
    s.imu_ang_vel[k] = v[3 + k];
    s.projected_gravity[k] = -R[6 + k];
    s.imu_lin_acc[k] = R[k] * acc[0] + R[3 + k] * acc[1] + R[6 + k] * acc[2];
  }
  for (int k = 0; k < 3; ++k) tally_.prev_base_vel[k] = v[k];
  for (int k = 0; k < 4; ++k) s.base_quat[k] = p[3 + k];
  for (size_t k = 0; k < map_.size(); ++k) {
    const Motor& mo = motors_[k];
    s.joint_pos[k] = data_->qpos[mo.qpos];
    s.joint_vel[k] = data_->qvel[mo.dof];
    s.joint_torque[k] = mo.tau;
    s.joint_target[k] = target_[k];
  }
  tally_.write(s);
}

io::Map MujocoWorld::save_state() const {
  throw Error("engine mujoco: an episode's state is saved in ODE only (training runs in ODE)");
}

void MujocoWorld::load_state(const io::Fields&) {
  throw Error("engine mujoco: an episode's state is restored in ODE only (training runs in ODE)");
}

}  // namespace wh::sim
