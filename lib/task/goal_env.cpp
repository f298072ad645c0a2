// One robot's goal-reaching task on one tile: observations, Table I rewards, terminations, saved state.
#include "task/goal_env.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/math.hpp"
#include "core/error.hpp"
#include "task/robot_file.hpp"

namespace wh::task {

const char* term_name(int term) {
  static const char* names[kTermCount] = {"proximity", "position",    "heading",   "success",        "progress", "turn",
                                          "torques",   "dof_acc",     "action_rate", "collision", "dof_pos_limits",
                                          "termination"};
  return term >= 0 && term < kTermCount ? names[term] : "?";
}

void TaskConfig::validate() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw UsageError(std::string("task setting out of range: ") + what);
  };
  need(episode_length_s > 0, "episode_length_s must be > 0");
  need(success_radius > 0 && position_radius >= success_radius, "need 0 < success_radius <= position_radius");
  need(max_tilt > 0 && max_tilt <= kPi, "max_tilt must be in (0, pi]");
  need(obs_clip > 0, "obs_clip must be > 0");
  need(noise_level >= 0, "noise_level must be >= 0");
  need(initial_levels >= 1 && initial_levels <= 10, "initial_levels must be in 1..10");
  need(demote_fraction >= 0 && demote_fraction <= 1, "demote_fraction must be in [0, 1]");
  need(friction_min > 0 && friction_max >= friction_min, "need 0 < friction_min <= friction_max");
  need(added_mass_min >= 0 && added_mass_max >= added_mass_min, "need 0 <= added_mass_min <= added_mass_max");
  need(push_interval_s > 0 && push_max_vel >= 0, "push_interval_s must be > 0 and push_max_vel >= 0");
  need(soft_dof_pos_limit > 0 && soft_dof_pos_limit <= 1, "soft_dof_pos_limit must be in (0, 1]");
  const Hardware& h = hardware;
  need(h.latency_min >= 0 && h.latency_max >= h.latency_min && h.latency_max <= 0.1,
       "need 0 <= latency-min <= latency-max <= 0.1 s");
  need(h.action_lag_max >= 0 && h.action_lag_max < 1, "action-lag-max must be in [0, 1)");
  need(h.imu_gyro_bias >= 0 && h.imu_tilt_bias >= 0, "imu-gyro-bias and imu-tilt-bias must be >= 0");
  need(h.motor_strength_error >= 0 && h.motor_strength_error < 1 && h.kp_error >= 0 && h.kp_error < 1 &&
           h.kd_error >= 0 && h.kd_error < 1,
       "motor-strength-error, kp-error and kd-error must be in [0, 1)");
  need(h.joint_friction_max >= 0 && h.joint_damping_max >= 0, "joint-friction-max and joint-damping-max must be >= 0");
}

double yaw_of(const std::array<double, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

const char* end_reason_name(EndReason r) {
  switch (r) {
    case EndReason::None: return "none";
    case EndReason::Success: return "success";
    case EndReason::Fall: return "fall";
    case EndReason::Timeout: return "timeout";
    case EndReason::BlowUp: return "blowup";
  }
  return "?";
}

GoalEnv::GoalEnv(std::shared_ptr<const robot::Model> model, const sim::SimConfig& sim_config,
                 const TaskConfig& task_config, uint64_t seed, sim::Engine engine, const sim::MujocoSettings& mujoco)
    : model_(std::move(model)), sim_cfg_(sim_config), cfg_(task_config), rng_(seed) {
  world_ = sim::make_simulator(engine, model_, sim_cfg_, sim::Ground::plane(0), seed, mujoco);
  const robot::JointMap& map = world_->joint_map();
  if (!map.wheely || map.size() != static_cast<size_t>(kActionSize))
    throw Error(model_->path + ": the goal task needs 12 leg joints and 4 wheels: give a robot file (robots/wheely.toml)");
  default_pos_ = map.default_pos;
  soft_lower_.assign(kActionSize, -1e9);
  soft_upper_.assign(kActionSize, 1e9);
  for (int k = 0; k < kActionSize; ++k) {
    const robot::Joint& j = model_->joints[map.model_joint[k]];
    if (!j.limited) continue;
    double mid = 0.5 * (j.lower + j.upper), half = 0.5 * (j.upper - j.lower) * cfg_.soft_dof_pos_limit;
    soft_lower_[k] = mid - half;
    soft_upper_[k] = mid + half;
  }
  // Which bodies end the episode on touching the ground, and which pay the collision term.
  const ContactRoles roles = contact_roles(*model_);
  terminal_bodies_ = roles.fall;
  penalised_bodies_ = roles.penalised;
  prev_joint_vel_.assign(kActionSize, 0.0);
  max_steps_ = static_cast<long long>(std::llround(cfg_.episode_length_s / sim_cfg_.control_dt()));
  // Every buffer the hardware draws fill, sized here, so that a reset allocates nothing.
  const TaskConfig::Hardware& hw = cfg_.hardware;
  if (hw.latency_max > 0) world_->reserve_action_delay(static_cast<int>(std::llround(hw.latency_max / sim_cfg_.dt)));
  if (hw.motor_strength_error > 0) actuator_.strength.assign(kActionSize, 1.0);
  if (hw.kp_error > 0) actuator_.kp_scale.assign(kActionSize, 1.0);
  if (hw.kd_error > 0) actuator_.kd_scale.assign(kActionSize, 1.0);
  if (hw.joint_friction_max > 0) actuator_.coulomb.assign(kActionSize, 0.0);
  if (hw.joint_damping_max > 0) actuator_.viscous.assign(kActionSize, 0.0);
}

bool TaskConfig::Hardware::any() const {
  return latency_max > 0 || action_lag_max > 0 || imu_gyro_bias > 0 || imu_tilt_bias > 0 || motor_strength_error > 0 ||
         kp_error > 0 || kd_error > 0 || joint_friction_max > 0 || joint_damping_max > 0;
}

namespace {
// The rotation that takes a vector in the base frame to the frame of an IMU mounted rolled and pitched by these
// angles (rad), row by row.
std::array<double, 9> imu_frame_from_base(double roll, double pitch) {
  const Eigen::Matrix3d mount =
      (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const Eigen::Matrix3d r = mount.transpose();
  return {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)};
}
}  // namespace

void GoalEnv::draw_hardware() {
  const TaskConfig::Hardware& hw = cfg_.hardware;
  if (hw.latency_max > 0) {
    const long long lo = std::llround(hw.latency_min / sim_cfg_.dt), hi = std::llround(hw.latency_max / sim_cfg_.dt);
    actuator_.delay_steps = static_cast<int>(lo + static_cast<long long>(rng_.below(static_cast<uint64_t>(hi - lo + 1))));
  }
  if (hw.action_lag_max > 0) actuator_.lag = rng_.uniform(0.0, hw.action_lag_max);
  if (hw.imu_gyro_bias > 0)
    for (double& b : gyro_bias_) b = rng_.uniform(-hw.imu_gyro_bias, hw.imu_gyro_bias);
  if (hw.imu_tilt_bias > 0) {
    for (double& a : imu_roll_pitch_) a = rng_.uniform(-hw.imu_tilt_bias, hw.imu_tilt_bias);
    imu_tilt_ = imu_frame_from_base(imu_roll_pitch_[0], imu_roll_pitch_[1]);
  }
  auto scales = [&](std::vector<double>& v, double e) {
    for (double& x : v) x = rng_.uniform(1 - e, 1 + e);
  };
  scales(actuator_.strength, hw.motor_strength_error);  // (each vector is empty unless its setting is on)
  scales(actuator_.kp_scale, hw.kp_error);
  scales(actuator_.kd_scale, hw.kd_error);
  for (double& x : actuator_.coulomb) x = rng_.uniform(0.0, hw.joint_friction_max);
  for (double& x : actuator_.viscous) x = rng_.uniform(0.0, hw.joint_damping_max);
  if (hw.latency_max > 0 || hw.action_lag_max > 0 || actuator_.any()) world_->set_actuator_errors(actuator_);
}

double goal_distance(const std::array<double, 3>& goal, const std::array<double, 3>& pos) {
  return std::hypot(pos[0] - goal[0], pos[1] - goal[1]);
}

double heading_error(const std::array<double, 3>& goal, const std::array<double, 3>& pos,
                     const std::array<double, 4>& quat) {
  double to_goal = std::atan2(goal[1] - pos[1], goal[0] - pos[0]);
  return wrap_angle(to_goal - yaw_of(quat));
}

const sim::World& GoalEnv::ode_world() const {
  if (world_->engine() != sim::Engine::Ode)
    throw Error(std::string("this environment runs in ") + sim::engine_name(world_->engine()) + ", not ODE");
  return static_cast<const sim::World&>(*world_);
}

double GoalEnv::goal_distance() const { return task::goal_distance(goal_, world_->state().base_pos); }

double GoalEnv::heading_error() const {
  const sim::State& s = world_->state();
  return task::heading_error(goal_, s.base_pos, s.base_quat);
}

void GoalEnv::reset(const terrain::Piece& piece, std::shared_ptr<const sim::Ground> ground, int level) {
  piece_ = &piece;
  if (ground != ground_) {
    world_->set_ground(ground);
    ground_ = std::move(ground);
  }
  ground_low_ = ground_->lowest();
  goal_ = piece.goal.center;
  if (cfg_.randomize_friction) world_->set_friction(rng_.uniform(cfg_.friction_min, cfg_.friction_max));
  if (cfg_.randomize_base_mass) world_->set_added_base_mass(rng_.uniform(cfg_.added_mass_min, cfg_.added_mass_max));
  sim::Spawn spawn;
  spawn.ground = piece.spawn.sample(rng_);
  spawn.heading = piece.spawn.heading;
  // After the spawn's draw, so that an evaluation with hardware errors starts from the same points as one without.
  if (cfg_.hardware.any()) draw_hardware();
  world_->reset(spawn);
  action_.fill(0.0);
  last_action_.fill(0.0);
  std::fill(prev_joint_vel_.begin(), prev_joint_vel_.end(), 0.0);
  stats_ = EpisodeStats{};
  stats_.level = level;
  stats_.start_distance = goal_distance();
  stats_.final_distance = stats_.start_distance;
  prev_abs_heading_ = std::fabs(heading_error());
  elapsed_offset_ = 0;
  write_observation();
}

void GoalEnv::write_observation() {
  const sim::State& s = world_->state();
  // The IMU as this episode's is: the gyro with its bias, the gravity vector in the frame it is mounted in.
  std::array<double, 3> gyro = s.imu_ang_vel, gravity = s.projected_gravity;
  if (cfg_.hardware.imu_gyro_bias > 0)
    for (int a = 0; a < 3; ++a) gyro[a] += gyro_bias_[a];
  if (cfg_.hardware.imu_tilt_bias > 0)
    for (int a = 0; a < 3; ++a)
      gravity[a] = imu_tilt_[3 * a] * s.projected_gravity[0] + imu_tilt_[3 * a + 1] * s.projected_gravity[1] +
                   imu_tilt_[3 * a + 2] * s.projected_gravity[2];
  Sensors sensors;
  sensors.imu_ang_vel = gyro.data();
  sensors.projected_gravity = gravity.data();
  sensors.joint_pos = s.joint_pos.data();
  sensors.joint_vel = s.joint_vel.data();
  task::write_observation(cfg_, sensors, default_pos_.data(), action_.data(), goal_distance(), heading_error(),
                          cfg_.obs_noise ? &rng_ : nullptr, obs_.data());
}

StepResult GoalEnv::step(const float* action) {
  StepResult r;
  last_action_ = action_;
  for (int k = 0; k < kActionSize; ++k) action_[k] = std::clamp(static_cast<double>(action[k]), -sim_cfg_.action_clip, sim_cfg_.action_clip);
  world_->set_action(action_.data());
  if (cfg_.push_robots && stats_.steps > 0) {
    long long interval = std::max<long long>(1, std::llround(cfg_.push_interval_s / sim_cfg_.control_dt()));
    if ((stats_.steps + elapsed_offset_) % interval == 0) {
      if (cfg_.push_impulse) {  // a shove: the same change of velocity whatever the robot's speed
        const double dvx = rng_.uniform(-cfg_.push_max_vel, cfg_.push_max_vel);
        const double dvy = rng_.uniform(-cfg_.push_max_vel, cfg_.push_max_vel);
        const std::array<double, 3>& v = world_->state().base_lin_vel;
        world_->push_base(v[0] + dvx, v[1] + dvy);
      } else {
        world_->push_base(rng_.uniform(-cfg_.push_max_vel, cfg_.push_max_vel),
                          rng_.uniform(-cfg_.push_max_vel, cfg_.push_max_vel));
      }
    }
  }
  world_->step();
  const sim::State& s = world_->state();
  const double dt = sim_cfg_.control_dt();
  ++stats_.steps;

  if (world_->blown_up()) {
    // The physics diverged: end the episode as a failure; the last good state stays in the observation.
    r.done = true;
    r.reason = EndReason::BlowUp;
    stats_.fell = true;
    stats_.duration = static_cast<double>(stats_.steps) * dt;
    return r;
  }

  const double dist = goal_distance();
  const double head = heading_error();
  std::array<double, kTermCount> v{};
  v[kProximity] = -dist * dt;
  v[kPosition] = (dist < cfg_.position_radius ? 1.0 : 0.0) * dt;
  v[kHeading] = -std::fabs(head) * dt;
  // Both shaping terms are differences of a potential (distance, |heading error|), so an episode's sum depends
  // only on where it started and ended: they speed learning up without changing what is best to do.
  v[kProgress] = stats_.final_distance - dist;  // = approach speed x dt; final_distance is still last step's
  v[kTurn] = prev_abs_heading_ - std::fabs(head);
  prev_abs_heading_ = std::fabs(head);
  double tau2 = 0, acc2 = 0, rate2 = 0, limits = 0;
  for (int k = 0; k < kActionSize; ++k) {
    tau2 += s.joint_torque[k] * s.joint_torque[k];
    double acc = (s.joint_vel[k] - prev_joint_vel_[k]) / dt;
    acc2 += acc * acc;
    double da = action_[k] - last_action_[k];
    rate2 += da * da;
    limits += std::max(0.0, soft_lower_[k] - s.joint_pos[k]) + std::max(0.0, s.joint_pos[k] - soft_upper_[k]);
    prev_joint_vel_[k] = s.joint_vel[k];
  }
  v[kTorques] = tau2 * dt;
  v[kDofAcc] = acc2 * dt;
  v[kActionRate] = rate2 * dt;
  v[kDofPosLimits] = limits * dt;
  int collisions = 0;
  for (int b : penalised_bodies_) collisions += s.body_contact[b] ? 1 : 0;
  v[kCollision] = collisions * dt;

  bool fell = false;
  for (int b : terminal_bodies_) fell = fell || s.body_contact[b];
  // projected gravity z is -cos(tilt)
  fell = fell || s.projected_gravity[2] > -std::cos(cfg_.max_tilt);
  fell = fell || s.base_pos[2] < ground_low_ - cfg_.fall_below;
  bool success = dist < cfg_.success_radius;
  bool timeout = !success && !fell && stats_.steps + elapsed_offset_ >= max_steps_;

  if (success) {
    r.done = true;
    r.reason = EndReason::Success;
    v[kSuccess] = 1.0;  // and no termination penalty
  } else if (fell) {
    r.done = true;
    r.reason = EndReason::Fall;
    v[kTermination] = 1.0;
  } else if (timeout) {
    r.done = true;
    r.timeout = true;
    r.reason = EndReason::Timeout;
  }
  for (int t = 0; t < kTermCount; ++t) {
    r.terms[t] = v[t] * cfg_.scale[t];
    r.reward += r.terms[t];
    stats_.terms[t] += r.terms[t];
  }
  stats_.reward += r.reward;
  double speed = std::hypot(s.base_lin_vel[0], s.base_lin_vel[1]);
  stats_.speed_sum += speed;
  stats_.max_speed = std::max(stats_.max_speed, speed);
  for (int k = 0; k < kActionSize; ++k) stats_.torque_sum += std::fabs(s.joint_torque[k]);
  stats_.energy = s.energy;
  stats_.final_distance = dist;
  stats_.duration = static_cast<double>(stats_.steps) * dt;
  stats_.success = success;
  stats_.fell = fell && !success;  // the episode ended as a success (the fall is forgiven, as its penalty is)
  stats_.timeout = timeout;
  write_observation();
  return r;
}

}  // namespace wh::task

namespace wh::task {

namespace {
template <size_t N>
std::vector<double> vec(const std::array<double, N>& a) { return std::vector<double>(a.begin(), a.end()); }
template <size_t N>
void unvec(const io::Fields& f, const char* key, std::array<double, N>& out) {
  std::vector<double> v = f.numbers(key, N);
  for (size_t i = 0; i < N; ++i) out[i] = v[i];
}
}  // namespace

io::Map GoalEnv::save_state() const {
  io::Map m;
  m.put("world", world_->save_state());
  auto st = rng_.state();
  m.put("rng", std::vector<uint64_t>(st.begin(), st.end()));
  m.put("goal", vec(goal_));
  m.put("action", vec(action_));
  m.put("last_action", vec(last_action_));
  m.put("prev_joint_vel", prev_joint_vel_);
  m.put("elapsed_offset", elapsed_offset_);
  m.put("prev_abs_heading", prev_abs_heading_);
  m.put("obs", std::vector<float>(obs_.begin(), obs_.end()));  // float32 in msgpack: exact
  if (cfg_.hardware.imu_gyro_bias > 0 || cfg_.hardware.imu_tilt_bias > 0)  // (the actuators' errors are the world's)
    m.put("imu_bias", std::vector<double>{gyro_bias_[0], gyro_bias_[1], gyro_bias_[2], imu_roll_pitch_[0], imu_roll_pitch_[1]});
  io::Map e;
  e.put("success", stats_.success).put("fell", stats_.fell).put("timeout", stats_.timeout);
  e.put("duration", stats_.duration).put("start_distance", stats_.start_distance);
  e.put("final_distance", stats_.final_distance).put("speed_sum", stats_.speed_sum).put("max_speed", stats_.max_speed);
  e.put("torque_sum", stats_.torque_sum).put("steps", stats_.steps).put("energy", stats_.energy);
  e.put("reward", stats_.reward).put("terms", vec(stats_.terms)).put("level", stats_.level);
  m.put("episode", e);
  return m;
}

void GoalEnv::load_state(const io::Fields& f, const terrain::Piece& piece, std::shared_ptr<const sim::Ground> ground) {
  piece_ = &piece;
  if (ground != ground_) {
    world_->set_ground(ground);
    ground_ = std::move(ground);
  }
  ground_low_ = ground_->lowest();
  world_->load_state(f.map("world"));
  const msgpack::object& r = f.get("rng");
  if (r.type != msgpack::type::ARRAY || r.via.array.size != 4) f.fail("rng", "four unsigned integers");
  std::array<uint64_t, 4> s{};
  for (int i = 0; i < 4; ++i) {
    if (r.via.array.ptr[i].type != msgpack::type::POSITIVE_INTEGER) f.fail("rng", "four unsigned integers");
    s[i] = r.via.array.ptr[i].via.u64;
  }
  rng_.set_state(s);
  unvec(f, "goal", goal_);
  unvec(f, "action", action_);
  unvec(f, "last_action", last_action_);
  prev_joint_vel_ = f.numbers("prev_joint_vel", kActionSize);
  elapsed_offset_ = f.integer("elapsed_offset");
  prev_abs_heading_ = f.number("prev_abs_heading");
  io::Fields e = f.map("episode");
  stats_.success = e.boolean("success");
  stats_.fell = e.boolean("fell");
  stats_.timeout = e.boolean("timeout");
  stats_.duration = e.number("duration");
  stats_.start_distance = e.number("start_distance");
  stats_.final_distance = e.number("final_distance");
  stats_.speed_sum = e.number("speed_sum");
  stats_.max_speed = e.number("max_speed");
  stats_.torque_sum = e.number("torque_sum");
  stats_.steps = e.integer("steps");
  stats_.energy = e.number("energy");
  stats_.reward = e.number("reward");
  unvec(e, "terms", stats_.terms);
  stats_.level = static_cast<int>(e.integer("level"));
  std::vector<float> obs = f.floats("obs", kObsSize);
  std::copy(obs.begin(), obs.end(), obs_.begin());
  if (cfg_.hardware.imu_gyro_bias > 0 || cfg_.hardware.imu_tilt_bias > 0) {
    const std::vector<double> b = f.numbers("imu_bias", 5);
    gyro_bias_ = {b[0], b[1], b[2]};
    imu_roll_pitch_ = {b[3], b[4]};
    imu_tilt_ = imu_frame_from_base(b[3], b[4]);
  }
}

}  // namespace wh::task
