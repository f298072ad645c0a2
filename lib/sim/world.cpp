// The World: construction on a model and a ground, reset to a spawn, and the settings changed between steps.
#include "sim/world.hpp"

#include <algorithm>
#include <cmath>

#include <ode/ode.h>

#include "core/error.hpp"
#include "sim/ode_pose.hpp"
#include "sim/ode_runtime.hpp"
#include "sim/world_internal.hpp"

namespace wh::sim {

using robot::Transform;
using robot::Vec3;

World::World(std::shared_ptr<const robot::Model> model, const SimConfig& config, std::shared_ptr<const Ground> ground,
             uint64_t seed)
    : model_(std::move(model)), cfg_(config), ground_(std::move(ground)), seed_(seed) {
  cfg_.validate();
  if (!model_ || model_->bodies.empty()) throw Error("simulator: no robot model");
  if (!ground_) throw Error("simulator: no ground");
  ode::ensure_thread();
  map_ = robot::joint_map(*model_);
  solver_ = cfg_.solver == Solver::QuickStep ? Solver::QuickStep : Solver::WorldStep;
  friction_ = cfg_.friction;

  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, -cfg_.gravity);
  dWorldSetERP(world_, cfg_.erp);
  dWorldSetCFM(world_, cfg_.cfm);
  dWorldSetContactSurfaceLayer(world_, cfg_.contact_layer);
  dWorldSetContactMaxCorrectingVel(world_, cfg_.contact_max_correcting_vel);
  dWorldSetQuickStepNumIterations(world_, cfg_.quickstep_iterations);
  dWorldSetQuickStepW(world_, cfg_.quickstep_sor);
  dWorldSetAutoDisableFlag(world_, 0);
  // Each world gets its own (self-threaded) implementation so worlds can be stepped from different threads.
  threading_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_), threading_);

  robot_space_ = dSimpleSpaceCreate(nullptr);
  terrain_space_ = dHashSpaceCreate(nullptr);
  dHashSpaceSetLevels(terrain_space_, -3, 5);
  ground_->build(terrain_space_);
  contact_group_ = dJointGroupCreate(0);

  const size_t na = map_.size(), nj = model_->joints.size(), nb = model_->bodies.size();
  q_.assign(na, 0);
  qdot_.assign(na, 0);
  target_.assign(na, 0);
  torque_.assign(na, 0);
  q_model_.assign(nj, 0);
  fk_.assign(nb, Transform::Identity());
  axis_.assign(nj, {0, 0, 0});
  qd_model_.assign(nj, 0);
  tau_model_.assign(nj, 0);
  net_force_.assign(nb, {0, 0, 0});
  saved_.assign(nb, {});
  motor_feedback_.assign(nj, {});
  feedback_.assign(kContactCapacity, {});
  contact_bodies_.assign(kContactCapacity, {0, false});
  tally_.resize(nb);
  state_.joint_pos.assign(na, 0);
  state_.joint_vel.assign(na, 0);
  state_.joint_torque.assign(na, 0);
  state_.joint_target.assign(na, 0);
  state_.body_contact.assign(nb, 0);
  state_.contact_force.assign(nb, 0);

  build_robot();
  reset(Spawn{});
}

World::~World() {
  if (contact_group_) dJointGroupDestroy(contact_group_);
  if (world_) {
    dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
    dWorldDestroy(world_);
  }
  if (robot_space_) dSpaceDestroy(robot_space_);
  if (terrain_space_) dSpaceDestroy(terrain_space_);
  for (void* d : trimesh_data_) dGeomTriMeshDataDestroy(static_cast<dTriMeshDataID>(d));
  if (threading_) dThreadingFreeImplementation(threading_);
}

void World::reset(const Spawn& spawn) {
  const robot::Model& m = *model_;
  lcp_cache_->clear_at_bound();  // an episode's physics must not depend on the one before it
  const size_t na = map_.size();
  if (!spawn.joint_pos.empty() && spawn.joint_pos.size() != na)
    throw UsageError("spawn joint positions: got " + std::to_string(spawn.joint_pos.size()) + ", expected " +
                     std::to_string(na));
  for (size_t j = 0; j < m.joints.size(); ++j) {
    const robot::Joint& jt = m.joints[j];
    q_model_[j] = jt.limited ? std::clamp(0.0, jt.lower, jt.upper) : 0.0;
  }
  for (size_t k = 0; k < na; ++k) {
    double q = spawn.joint_pos.empty() ? map_.default_pos[k] : spawn.joint_pos[k];
    if (!std::isfinite(q)) throw UsageError("spawn joint position " + map_.names[k] + " is not finite");
    q_model_[map_.model_joint[k]] = q;
  }
  m.forward_kinematics(q_model_.data(), fk_.data());
  Transform root = Transform::Identity();
  if (!m.fixed_base()) {
    for (double v : spawn.ground)
      if (!std::isfinite(v)) throw UsageError("spawn point is not finite");
    if (!std::isfinite(spawn.heading)) throw UsageError("spawn heading is not finite");
    const double h = spawn.height >= 0 ? spawn.height : cfg_.spawn_height;
    root.translation() = Vec3(spawn.ground[0], spawn.ground[1], spawn.ground[2] + h);
    root.linear() = Eigen::AngleAxisd(spawn.heading, Vec3::UnitZ()).toRotationMatrix();
  }
  for (size_t i = 0; i < m.bodies.size(); ++i)
    if (bodies_[i]) set_body_pose(bodies_[i], root * fk_[i], m.bodies[i].com);
  for (size_t j = 0; j < motors_.size(); ++j) {
    Motor& mo = motors_[j];
    if (!mo.prismatic) mo.wrapped = dJointGetHingeAngle(mo.joint);
    qd_model_[j] = 0;
    tau_model_[j] = 0;
  }
  for (size_t k = 0; k < na; ++k) {
    q_[k] = q_model_[map_.model_joint[k]];
    qdot_[k] = 0;
    torque_[k] = 0;
    target_[k] = map_.velocity_control[k] ? 0.0 : map_.default_pos[k];
  }
  if (errors_.delay_steps > 0) {  // until the first command has gone through the delay, the motors hold the pose
    for (int s = 0; s <= errors_.delay_steps; ++s)
      std::copy(target_.begin(), target_.end(), delay_line_.begin() + static_cast<std::ptrdiff_t>(s * na));
    delay_head_ = 0;
  }
  dJointGroupEmpty(contact_group_);
  contact_count_ = 0;
  self_contact_count_ = 0;
  tally_.begin_episode(state_);
  // The reordering seed restarts with each episode, so an episode depends only on the world seed and its inputs.
  reorder_seed_ = seed_ * 0x9e3779b97f4a7c15ull + 0x2545f4914f6cdd1dull;
  state_.t = 0;
  state_.step = 0;
  state_.energy = 0;
  state_.blown_up = false;
  sense();  // at rest: the accelerometer reads -g in the base frame
}

void World::set_action(const double* action) {
  for (size_t k = 0; k < map_.size(); ++k) {
    double a = action[k];
    if (!std::isfinite(a)) a = 0;  // callers reject non-finite input; never let one reach ODE
    a = std::clamp(a, -cfg_.action_clip, cfg_.action_clip);
    const double t =
        map_.velocity_control[k] ? cfg_.wheel_action_scale * a : map_.default_pos[k] + cfg_.leg_action_scale * a;
    target_[k] = errors_.lag > 0 ? errors_.lag * target_[k] + (1 - errors_.lag) * t : t;
  }
}

void World::set_targets(const double* targets) {
  for (size_t k = 0; k < map_.size(); ++k) {
    const double t = std::isfinite(targets[k]) ? targets[k] : 0.0;
    target_[k] = errors_.lag > 0 ? errors_.lag * target_[k] + (1 - errors_.lag) * t : t;
  }
}

bool ActuatorErrors::any() const {
  return delay_steps != 0 || lag != 0 || !strength.empty() || !kp_scale.empty() || !kd_scale.empty() ||
         !coulomb.empty() || !viscous.empty();
}

void World::reserve_action_delay(int steps) {
  if (steps < 0 || steps > kMaxActionDelaySteps)
    throw UsageError("action delay: expected 0 to " + std::to_string(kMaxActionDelaySteps) + " physics steps");
  const size_t need = static_cast<size_t>(steps + 1) * map_.size();
  if (delay_line_.size() < need) delay_line_.resize(need);
}

void World::set_actuator_errors(const ActuatorErrors& e) {
  const size_t na = map_.size();
  if (e.delay_steps < 0 || e.delay_steps > kMaxActionDelaySteps)
    throw UsageError("action delay: expected 0 to " + std::to_string(kMaxActionDelaySteps) + " physics steps");
  if (!(e.lag >= 0 && e.lag < 1)) throw UsageError("action lag: expected a number in [0, 1)");
  for (const auto* v : {&e.strength, &e.kp_scale, &e.kd_scale, &e.coulomb, &e.viscous}) {
    if (!v->empty() && v->size() != na)
      throw UsageError("actuator errors: expected " + std::to_string(na) + " values (one per joint), got " +
                       std::to_string(v->size()));
    for (double x : *v)
      if (!std::isfinite(x) || x < 0) throw UsageError("actuator errors: expected finite values >= 0");
  }
  for (const auto* v : {&e.strength, &e.kp_scale, &e.kd_scale})
    for (double x : *v)
      if (!(x > 0)) throw UsageError("actuator errors: strength and gain scales must be above 0");
  reserve_action_delay(e.delay_steps);
  errors_ = e;
  apply_gains();
  for (int s = 0; s <= errors_.delay_steps && errors_.delay_steps > 0; ++s)  // (reset fills it again)
    std::copy(target_.begin(), target_.end(), delay_line_.begin() + static_cast<std::ptrdiff_t>(s * na));
  delay_head_ = 0;
  // Joint friction: the friction motors built beside the joints' (build_robot), enabled only while some joint has
  // friction, so that worlds without it step exactly the rows they had.
  bool any_friction = false;
  for (const auto* v : {&e.coulomb, &e.viscous})
    for (double x : *v) any_friction = any_friction || x > 0;
  for (size_t j = 0; j < friction_motors_.size(); ++j) {
    dJointID f = friction_motors_[j];
    if (!f) continue;
    if (!any_friction) {
      dJointDisable(f);
      continue;
    }
    dJointEnable(f);
    const int k = action_of_model_[j];
    const double coulomb = e.coulomb.empty() ? 0.0 : e.coulomb[k], viscous = e.viscous.empty() ? 0.0 : e.viscous[k];
    // Row 1 holds the joint still up to its Coulomb friction (ODE's dry friction), row 2 is a damper, tau = -c qd'
    // (implicit); a row with FMax 0 is no row at all.
    const double values[] = {0, coulomb, 0, viscous > 0 ? dInfinity : 0.0, viscous > 0 ? 1 / viscous : 0.0};
    const int params[] = {dParamVel, dParamFMax, dParamVel2, dParamFMax2, dParamCFM2};
    for (int p = 0; p < (viscous > 0 ? 5 : 4); ++p) {
      if (motors_[j].prismatic) dJointSetLMotorParam(f, params[p], values[p]);
      else dJointSetAMotorParam(f, params[p], values[p]);
    }
  }
}

// Each driven motor's gains and effort: the settings' and the URDF's, times this episode's scales (strength scales
// the whole PD torque, so both gains and the effort).
void World::apply_gains() {
  for (size_t j = 0; j < motors_.size(); ++j) {
    Motor& mo = motors_[j];
    mo.effort = model_->joints[j].effort;
    const int k = action_of_model_[j];
    if (k < 0) continue;
    mo.kp = mo.velocity_control ? cfg_.wheel_kp : cfg_.leg_kp;
    mo.kd = mo.velocity_control ? cfg_.wheel_kd : cfg_.leg_kd;
    if (!errors_.kp_scale.empty()) mo.kp *= errors_.kp_scale[k];
    if (!errors_.kd_scale.empty()) mo.kd *= errors_.kd_scale[k];
    if (!errors_.strength.empty()) {
      mo.kp *= errors_.strength[k];
      mo.kd *= errors_.strength[k];
      mo.effort *= errors_.strength[k];
    }
  }
}

double World::joint_velocity(size_t k) const { return qdot_[k]; }

void World::set_friction(double mu) {
  if (!(mu >= 0) || !std::isfinite(mu)) throw UsageError("friction must be a finite number >= 0");
  friction_ = mu;
}

void World::set_added_base_mass(double kg) {
  const robot::Body& b = model_->bodies[base_];
  if (!std::isfinite(kg) || kg <= -b.mass) throw UsageError("added base mass must be finite and above minus the base mass");
  // A point mass at the centre of mass: the mass grows, the inertia about the centre does not.
  dMass mass;
  dMassSetZero(&mass);
  dMassSetParameters(&mass, b.mass + kg, 0, 0, 0, b.inertia(0, 0), b.inertia(1, 1), b.inertia(2, 2), b.inertia(0, 1),
                     b.inertia(0, 2), b.inertia(1, 2));
  dBodySetMass(bodies_[base_], &mass);
  added_mass_ = kg;
}

void World::set_ground(std::shared_ptr<const Ground> ground) {
  if (!ground) throw Error("simulator: no ground");
  dJointGroupEmpty(contact_group_);
  contact_count_ = 0;
  dSpaceDestroy(terrain_space_);  // destroys the terrain geoms with it
  terrain_space_ = dHashSpaceCreate(nullptr);
  dHashSpaceSetLevels(terrain_space_, -3, 5);
  ground_ = std::move(ground);
  ground_->build(terrain_space_);
}

void World::push_base(double vx, double vy) {
  if (!std::isfinite(vx) || !std::isfinite(vy)) throw UsageError("push velocity must be finite");
  const double dvx = vx - state_.base_lin_vel[0], dvy = vy - state_.base_lin_vel[1];
  for (dBodyID b : bodies_) {
    if (!b) continue;
    const dReal* v = dBodyGetLinearVel(b);
    dBodySetLinearVel(b, v[0] + dvx, v[1] + dvy, v[2]);
  }
  tally_.shift_base_vel(dvx, dvy);
}

}  // namespace wh::sim
