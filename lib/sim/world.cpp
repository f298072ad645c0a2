#include "sim/world.hpp"

#include "sim/wheel_contact.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <ode/ode.h>

#include "io/error.hpp"
#include "sim/ode_pose.hpp"
#include "sim/ode_runtime.hpp"

namespace wh::sim {

namespace {

constexpr size_t kContactCapacity = 1024;
constexpr double kTwoPi = 6.283185307179586;
// ODE measures hinge angles in (-pi, pi] from the pose the hinge was made in; stops must stay clear of +-pi.
constexpr double kStopMargin = 0.05;

static_assert(sizeof(dJointFeedback) == 16 * sizeof(double), "dJointFeedback layout");
static_assert(sizeof(dTriIndex) == sizeof(int), "trimesh index size");

using robot::Transform;
using robot::Vec3;

dJointFeedback* as_feedback(std::array<double, 16>& a) { return reinterpret_cast<dJointFeedback*>(a.data()); }

inline double dot3(const dReal* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

void set_body_pose(dBodyID b, const Transform& link, const Vec3& com) {
  Vec3 p = link * com;
  dBodySetPosition(b, p.x(), p.y(), p.z());
  dMatrix3 R;
  to_ode_rotation(link.linear(), R);
  dBodySetRotation(b, R);
  dBodySetLinearVel(b, 0, 0, 0);
  dBodySetAngularVel(b, 0, 0, 0);
  dBodySetForce(b, 0, 0, 0);
  dBodySetTorque(b, 0, 0, 0);
}

const char* solver_name(Solver s) {
  switch (s) {
    case Solver::Auto: return "auto";
    case Solver::QuickStep: return "quickstep";
    case Solver::WorldStep: return "worldstep";
  }
  return "?";
}

Solver parse_solver(const std::string& s) {
  if (s == "auto") return Solver::Auto;
  if (s == "quickstep") return Solver::QuickStep;
  if (s == "worldstep") return Solver::WorldStep;
  throw UsageError("solver '" + s + "': expected auto, quickstep or worldstep");
}

void SimConfig::validate() const {
  auto bad = [](const std::string& what) { throw UsageError("simulator setting " + what); };
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(dt > 0 && dt <= 0.1)) bad("dt must be in (0, 0.1] s");
  if (decimation < 1 || decimation > 1000) bad("decimation must be in 1..1000");
  if (!finite(gravity)) bad("gravity must be finite");
  if (quickstep_iterations < 1 || quickstep_iterations > 10000) bad("quickstep iterations must be in 1..10000");
  if (!(quickstep_sor > 0 && quickstep_sor < 2)) bad("quickstep SOR factor must be in (0, 2)");
  if (!(erp >= 0 && erp <= 1) || !(contact_erp >= 0 && contact_erp <= 1)) bad("ERP must be in [0, 1]");
  if (!(cfm >= 0 && finite(cfm)) || !(contact_cfm >= 0 && finite(contact_cfm))) bad("CFM must be >= 0");
  if (!(friction >= 0 && finite(friction))) bad("friction must be >= 0");
  if (!(held_read_tolerance >= 0 && held_read_tolerance < 0.1)) bad("held read tolerance must be in [0, 0.1)");
  if (!(wheel_roll_friction >= 0 && finite(wheel_roll_friction)) || !(wheel_side_friction >= 0 && finite(wheel_side_friction)))
    bad("wheel friction factors must be >= 0");
  if (!(contact_layer >= 0 && finite(contact_layer))) bad("contact layer must be >= 0");
  if (!(contact_max_correcting_vel > 0)) bad("contact max correcting velocity must be > 0");
  if (max_contacts_per_pair < 1 || max_contacts_per_pair > 8) bad("contacts per pair must be in 1..8");
  for (double g : {leg_kp, leg_kd, wheel_kp, wheel_kd})
    if (!(g >= 0 && finite(g))) bad("gains must be >= 0");
  if (!finite(leg_action_scale) || !finite(wheel_action_scale)) bad("action scales must be finite");
  if (!(action_clip > 0)) bad("action clip must be > 0");
  if (!(spawn_height >= 0 && finite(spawn_height))) bad("spawn height must be >= 0");
  if (!(max_linear_speed > 0) || !(max_angular_speed > 0)) bad("blow-up speed limits must be > 0");
}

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
  touched_.assign(nb, 0);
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

void World::build_robot() {
  const robot::Model& m = *model_;
  const size_t nb = m.bodies.size();
  // Hinges are made with every limited joint at the middle of its range, so ODE's angle (measured from there)
  // wraps at +-pi half a turn away from the stops: a joint pushed hard into a stop at pi would otherwise read
  // -pi and be "corrected" the long way round.
  q_ref_.assign(m.joints.size(), 0.0);
  for (size_t j = 0; j < m.joints.size(); ++j)
    if (m.joints[j].limited && m.joints[j].type == robot::JointType::Revolute)
      q_ref_[j] = 0.5 * (m.joints[j].lower + m.joints[j].upper);
  m.forward_kinematics(q_ref_.data(), fk_.data());
  bodies_.assign(nb, nullptr);
  base_ = m.fixed_base() ? 1 : 0;
  if (base_ >= nb) throw Error(m.path + ": no moving body");

  size_t geom_total = 0;
  for (const robot::Body& b : m.bodies) geom_total += b.collisions.size();
  geom_info_.reserve(geom_total);  // geoms keep pointers into it

  for (size_t i = 0; i < nb; ++i) {
    const robot::Body& b = m.bodies[i];
    if (b.is_world) continue;
    dBodyID body = dBodyCreate(world_);
    dMass mass;
    dMassSetZero(&mass);
    dMassSetParameters(&mass, b.mass, 0, 0, 0, b.inertia(0, 0), b.inertia(1, 1), b.inertia(2, 2), b.inertia(0, 1),
                       b.inertia(0, 2), b.inertia(1, 2));
    dBodySetMass(body, &mass);
    set_body_pose(body, fk_[i], b.com);
    bodies_[i] = body;
    for (const robot::Collision& c : b.collisions) {
      dGeomID g = nullptr;
      switch (c.type) {
        case robot::GeomType::Box: g = dCreateBox(robot_space_, c.size.x(), c.size.y(), c.size.z()); break;
        case robot::GeomType::Sphere: g = dCreateSphere(robot_space_, c.radius); break;
        case robot::GeomType::Cylinder: g = dCreateCylinder(robot_space_, c.radius, c.length); break;
        case robot::GeomType::Capsule: g = dCreateCapsule(robot_space_, c.radius, c.length); break;
        case robot::GeomType::Mesh: {
          dTriMeshDataID data = dGeomTriMeshDataCreate();
          const robot::TriMesh& tm = *c.mesh;
          dGeomTriMeshDataBuildDouble(data, tm.vertices.data(), 3 * sizeof(double),
                                      static_cast<int>(tm.vertices.size() / 3), tm.indices.data(),
                                      static_cast<int>(tm.indices.size()), 3 * sizeof(int));
          trimesh_data_.push_back(data);
          g = dCreateTriMesh(robot_space_, data, nullptr, nullptr, nullptr);
          break;
        }
      }
      dGeomSetBody(g, body);
      Vec3 off = c.origin.translation() - b.com;
      dGeomSetOffsetPosition(g, off.x(), off.y(), off.z());
      dMatrix3 R;
      to_ode_rotation(c.origin.linear(), R);
      dGeomSetOffsetRotation(g, R);
      geom_info_.push_back({static_cast<int>(i), -1});
      dGeomSetData(g, &geom_info_.back());
      geoms_.push_back(g);
    }
  }

  adjacent_.assign(nb * nb, 0);
  motors_.assign(m.joints.size(), Motor{});
  std::vector<int> action_of(m.joints.size(), -1);
  for (size_t k = 0; k < map_.size(); ++k) action_of[map_.model_joint[k]] = static_cast<int>(k);
  for (size_t j = 0; j < m.joints.size(); ++j) {
    const robot::Joint& jt = m.joints[j];
    Motor& mo = motors_[j];
    mo.model_joint = static_cast<int>(j);
    mo.prismatic = jt.type == robot::JointType::Prismatic;
    mo.continuous = jt.type == robot::JointType::Continuous;
    dBodyID child = bodies_[jt.child];
    dBodyID parent = bodies_[jt.parent];  // nullptr: the fixed world
    Vec3 anchor = fk_[jt.child].translation();
    Vec3 axis = fk_[jt.child].linear() * jt.axis;
    if (mo.prismatic) {
      mo.joint = dJointCreateSlider(world_, nullptr);
      dJointAttach(mo.joint, child, parent);
      dJointSetSliderAxis(mo.joint, axis.x(), axis.y(), axis.z());
      if (jt.limited) {
        dJointSetSliderParam(mo.joint, dParamLoStop, jt.lower);
        dJointSetSliderParam(mo.joint, dParamHiStop, jt.upper);
      }
      mo.motor = dJointCreateLMotor(world_, nullptr);
      dJointAttach(mo.motor, child, parent);
      dJointSetLMotorNumAxes(mo.motor, 1);
      dJointSetLMotorAxis(mo.motor, 0, 1, axis.x(), axis.y(), axis.z());
      dJointSetLMotorParam(mo.motor, dParamFMax, 0);
    } else {
      mo.joint = dJointCreateHinge(world_, nullptr);
      dJointAttach(mo.joint, child, parent);
      dJointSetHingeAnchor(mo.joint, anchor.x(), anchor.y(), anchor.z());
      dJointSetHingeAxis(mo.joint, axis.x(), axis.y(), axis.z());
      if (jt.limited) {
        double lo = std::max(jt.lower - q_ref_[j], -M_PI + kStopMargin);
        double hi = std::min(jt.upper - q_ref_[j], M_PI - kStopMargin);
        if (lo > hi) lo = hi = 0.5 * (lo + hi);
        dJointSetHingeParam(mo.joint, dParamLoStop, lo);
        dJointSetHingeParam(mo.joint, dParamHiStop, hi);
      }
      mo.motor = dJointCreateAMotor(world_, nullptr);
      dJointAttach(mo.motor, child, parent);
      dJointSetAMotorMode(mo.motor, dAMotorUser);
      dJointSetAMotorNumAxes(mo.motor, 1);
      dJointSetAMotorAxis(mo.motor, 0, 1, axis.x(), axis.y(), axis.z());
      dJointSetAMotorParam(mo.motor, dParamFMax, 0);
    }
    dJointSetFeedback(mo.motor, as_feedback(motor_feedback_[j]));
    const int k = action_of[j];
    if (k >= 0) {
      mo.velocity_control = map_.velocity_control[k];
      mo.kp = mo.velocity_control ? cfg_.wheel_kp : cfg_.leg_kp;
      mo.kd = mo.velocity_control ? cfg_.wheel_kd : cfg_.leg_kd;
    }
    mo.effort = jt.effort;
    mo.max_speed = cfg_.velocity_limits && action_of[j] >= 0 ? jt.velocity : 0.0;
    has_speed_limits_ = has_speed_limits_ || mo.max_speed > 0;
    adjacent_[jt.parent * nb + jt.child] = adjacent_[jt.child * nb + jt.parent] = 1;
  }
  // Shapes on a continuous joint's child body roll: their contacts use the rolling direction.
  for (GeomInfo& gi : geom_info_) {
    const int pj = m.bodies[gi.body].parent_joint;
    if (pj >= 0 && m.joints[pj].type == robot::JointType::Continuous) gi.wheel_joint = pj;
  }
  action_of_model_ = action_of;
  q_model_ = q_ref_;
  read_joints();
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
  dJointGroupEmpty(contact_group_);
  contact_count_ = 0;
  self_contact_count_ = 0;
  std::fill(touched_.begin(), touched_.end(), 0);
  std::fill(state_.contact_force.begin(), state_.contact_force.end(), 0.0);
  state_.ground_force = {0, 0, 0};
  state_.contacts = state_.self_contacts = 0;
  power_acc_ = 0;
  substeps_ = 0;
  prev_base_vel_ = {0, 0, 0};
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
    target_[k] = map_.velocity_control[k] ? cfg_.wheel_action_scale * a
                                          : map_.default_pos[k] + cfg_.leg_action_scale * a;
  }
}

void World::set_targets(const double* targets) {
  for (size_t k = 0; k < map_.size(); ++k) target_[k] = std::isfinite(targets[k]) ? targets[k] : 0.0;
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
  prev_base_vel_[0] += dvx;  // a push is not an acceleration the IMU would see over the step
  prev_base_vel_[1] += dvy;
}

// Reads every joint's position (hinges unwrapped, so continuous joints count turns) and velocity from ODE.
void World::read_joints() {
  for (size_t j = 0; j < motors_.size(); ++j) {
    Motor& mo = motors_[j];
    if (mo.prismatic) {
      q_model_[j] = dJointGetSliderPosition(mo.joint);
      qd_model_[j] = dJointGetSliderPositionRate(mo.joint);
    } else {
      const double a = dJointGetHingeAngle(mo.joint);
      q_model_[j] += std::remainder(a - mo.wrapped, kTwoPi);
      mo.wrapped = a;
      qd_model_[j] = dJointGetHingeAngleRate(mo.joint);
    }
  }
  for (size_t k = 0; k < map_.size(); ++k) {
    q_[k] = q_model_[map_.model_joint[k]];
    qdot_[k] = qd_model_[map_.model_joint[k]];
  }
}

// Sets each joint's motor row so that its constraint force is the implicit, effort-clipped PD torque:
// ODE solves J v' = vel - CFM lambda, so with CFM = 1 / D the row's torque is lambda = D (vel - qd').
void World::apply_motors() {
  const double h = cfg_.dt;
  const bool lcp_tries_unbounded = solver_ == Solver::WorldStep && cfg_.sparse_lcp && ode::fast_lcp();
  for (size_t j = 0; j < motors_.size(); ++j) {
    Motor& mo = motors_[j];
    const double damping = cfg_.urdf_damping ? model_->joints[j].damping : 0.0;
    const double q = q_model_[j], qd = qd_model_[j];
    const int k = action_of_model_[j];
    double denom = 0, vel = 0;
    if (k >= 0 && mo.velocity_control) {
      // tau = Kp (w* - qd') - Kd (qd' - qd) / h - c qd'
      denom = mo.kp + mo.kd / h + damping;
      if (denom > 0) vel = (mo.kp * target_[k] + mo.kd * qd / h) / denom;
    } else if (k >= 0) {
      // tau = Kp (q* - (q + h qd')) - Kd qd' - c qd'
      denom = mo.kp * h + mo.kd + damping;
      if (denom > 0) vel = mo.kp * (target_[k] - q) / denom;
    } else {
      denom = damping;  // a joint the controller does not drive: only its URDF damping, if enabled
    }
    const bool on = denom > 0 && mo.effort > 0;
    double cfm = on ? 1.0 / denom : 0.0;
    // At its rated speed a motor cannot drive the joint faster: it holds that speed (within its effort).
    // (A joint held last step reads a hair under its rated speed: ODE reports the rate about the end-of-step axis,
    // the row held it about the start-of-step one. Without the tolerance it would flicker out and back, each time
    // costing a second step.)
    const double at_limit = mo.holding ? mo.max_speed * (1 - cfg_.held_read_tolerance) : mo.max_speed;
    mo.holding = on && k >= 0 && mo.max_speed > 0 && std::abs(qd) >= at_limit && (vel - qd) * qd > 0;
    // Held on only by that tolerance: checked after the step (fix_motors), as a guess.
    mo.predicted = mo.holding && std::abs(qd) < mo.max_speed;
    mo.pd_vel = vel;
    mo.pd_gain = denom;
    if (mo.holding) {
      vel = std::copysign(mo.max_speed, qd);
      cfm = 0;
    }
    if (!on) mo.holding = true;  // nothing to hold: a passive joint is never switched
    // A motor well inside its effort last step is solved as an unbounded row (part of the solver's direct
    // factorisation, much cheaper than a bounded one); the step is redone bounded if it overshoots the effort.
    // (Our LCP driver, ode_lcp.cpp, does this itself inside one solve, so with it every motor row keeps its bound.)
    mo.unbounded = on && cfg_.unbounded_motors && !lcp_tries_unbounded && !mo.holding &&
                   std::abs(tau_model_[j]) < 0.7 * mo.effort;
    const double fmax = !on ? 0.0 : mo.unbounded ? dInfinity : mo.effort;
    if (mo.prismatic) {
      dJointSetLMotorParam(mo.motor, dParamVel, vel);
      dJointSetLMotorParam(mo.motor, dParamCFM, cfm);
      dJointSetLMotorParam(mo.motor, dParamFMax, fmax);
    } else {
      dJointSetAMotorParam(mo.motor, dParamVel, vel);
      dJointSetAMotorParam(mo.motor, dParamCFM, cfm);
      dJointSetAMotorParam(mo.motor, dParamFMax, fmax);
    }
    dVector3 ax;
    if (mo.prismatic) dJointGetSliderAxis(mo.joint, ax);
    else dJointGetHingeAxis(mo.joint, ax);
    axis_[j] = {ax[0], ax[1], ax[2]};
  }
}

void World::near_callback(void* data, dGeomID a, dGeomID b) {
  World* w = static_cast<World*>(data);
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &World::near_callback);
    return;
  }
  const bool ra = dGeomGetData(a) != nullptr, rb = dGeomGetData(b) != nullptr;
  if (ra && !rb) w->add_contacts(a, b, true);
  else if (rb && !ra) w->add_contacts(b, a, true);
}

void World::self_callback(void* data, dGeomID a, dGeomID b) {
  World* w = static_cast<World*>(data);
  const auto* ia = static_cast<const GeomInfo*>(dGeomGetData(a));
  const auto* ib = static_cast<const GeomInfo*>(dGeomGetData(b));
  if (!ia || !ib || ia->body == ib->body) return;
  const size_t nb = w->model_->bodies.size();
  if (w->adjacent_[ia->body * nb + ib->body]) return;
  w->add_contacts(a, b, false);
}

void World::add_contacts(dGeomID g1, dGeomID g2, bool with_terrain) {
  dContactGeom cg[8];
  int n = -1;
  if (with_terrain && cfg_.wheel_face_contacts && dGeomGetClass(g1) == dCylinderClass && dGeomGetClass(g2) == dBoxClass)
    n = collide_cylinder_box_top(g1, g2, cfg_.max_contacts_per_pair, cg);
  if (n < 0) n = dCollide(g1, g2, cfg_.max_contacts_per_pair, cg, sizeof(dContactGeom));
  if (n <= 0) return;
  // Colliders often report one touch as several points a few millimetres apart (a wheel's rim on a box):
  // keep the deepest of each such cluster. Every contact costs the exact solver three rows.
  if (cfg_.contact_merge_distance > 0 && n > 1) {
    const double d2 = cfg_.contact_merge_distance * cfg_.contact_merge_distance;
    int kept = 0;
    for (int i = 0; i < n; ++i) {
      int same = -1;
      for (int k = 0; k < kept && same < 0; ++k) {
        const dReal* a = cg[i].pos;
        const dReal* b = cg[k].pos;
        const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        const double cosn = cg[i].normal[0] * cg[k].normal[0] + cg[i].normal[1] * cg[k].normal[1] +
                            cg[i].normal[2] * cg[k].normal[2];
        if (dx * dx + dy * dy + dz * dz < d2 && cosn > 0.95) same = k;
      }
      if (same < 0) cg[kept++] = cg[i];
      else if (cg[i].depth > cg[same].depth) cg[same] = cg[i];
    }
    n = kept;
  }
  const auto* info = static_cast<const GeomInfo*>(dGeomGetData(g1));
  dBodyID b1 = dGeomGetBody(g1), b2 = dGeomGetBody(g2);
  for (int i = 0; i < n; ++i) {
    if (contact_count_ + self_contact_count_ >= static_cast<int>(kContactCapacity)) return;
    dContact c;
    c.geom = cg[i];
    c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = friction_;
    c.surface.mu2 = friction_;
    c.surface.bounce = 0;
    c.surface.bounce_vel = 0;
    c.surface.soft_erp = cfg_.contact_erp;
    c.surface.soft_cfm = cfg_.contact_cfm;
    c.surface.motion1 = c.surface.motion2 = c.surface.motionN = 0;
    c.surface.slip1 = c.surface.slip2 = 0;
    const dReal* nrm = cg[i].normal;
    bool dir_set = false;
    if (with_terrain && info->wheel_joint >= 0) {
      // Rolling direction = wheel axis x normal: the wheel rolls freely along it and grips across it.
      const auto& a = axis_[info->wheel_joint];
      double d[3] = {a[1] * nrm[2] - a[2] * nrm[1], a[2] * nrm[0] - a[0] * nrm[2], a[0] * nrm[1] - a[1] * nrm[0]};
      double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (len > 0.2) {
        for (int k = 0; k < 3; ++k) c.fdir1[k] = d[k] / len;
        c.surface.mode |= dContactFDir1 | dContactMu2;
        c.surface.mu = friction_ * cfg_.wheel_roll_friction;
        c.surface.mu2 = friction_ * cfg_.wheel_side_friction;
        dir_set = true;
      }
    }
    if (!dir_set) {
      // Align the friction pyramid with the sliding direction (or the downhill direction at rest), so that
      // Coulomb's limit mu N holds along the direction that matters instead of up to sqrt(2) mu N.
      dVector3 v1 = {0, 0, 0, 0}, v2 = {0, 0, 0, 0};
      if (b1) dBodyGetPointVel(b1, cg[i].pos[0], cg[i].pos[1], cg[i].pos[2], v1);
      if (b2) dBodyGetPointVel(b2, cg[i].pos[0], cg[i].pos[1], cg[i].pos[2], v2);
      double v[3] = {v1[0] - v2[0], v1[1] - v2[1], v1[2] - v2[2]};
      double vn = v[0] * nrm[0] + v[1] * nrm[1] + v[2] * nrm[2];
      double t[3] = {v[0] - vn * nrm[0], v[1] - vn * nrm[1], v[2] - vn * nrm[2]};
      double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
      if (len < 1e-4) {
        // Downhill: gravity's direction (0, 0, -1) minus its normal part.
        t[0] = nrm[2] * nrm[0];
        t[1] = nrm[2] * nrm[1];
        t[2] = nrm[2] * nrm[2] - 1.0;
        len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
      }
      if (len > 1e-6) {
        for (int k = 0; k < 3; ++k) c.fdir1[k] = t[k] / len;
        c.surface.mode |= dContactFDir1;
      }
    }
    dJointID j = dJointCreateContact(world_, contact_group_, &c);
    dJointAttach(j, b1, b2);
    if (with_terrain) {
      dJointSetFeedback(j, as_feedback(feedback_[contact_count_]));
      contact_bodies_[contact_count_] = {info->body, info->wheel_joint >= 0};
      ++contact_count_;
    } else {
      ++self_contact_count_;
    }
  }
}

bool World::check_finite_and_sane() {
  const double vmax2 = cfg_.max_linear_speed * cfg_.max_linear_speed;
  const double wmax2 = cfg_.max_angular_speed * cfg_.max_angular_speed;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    dBodyID b = bodies_[i];
    if (!b) continue;
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    const char* why = nullptr;
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(p[k]) || !std::isfinite(v[k]) || !std::isfinite(w[k])) why = "non-finite state";
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(q[k])) why = "non-finite state";
    if (!why && v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > vmax2) why = "linear speed over the limit";
    if (!why && w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > wmax2) why = "angular speed over the limit";
    if (why) {
      blow_up_reason_ = why;
      blow_up_body_ = static_cast<int>(i);
      return false;
    }
  }
  return true;
}

void World::physics_step() {
  if (state_.blown_up) return;
  const bool timed = cfg_.profile;
  auto t0 = timed ? Clock::now() : Clock::time_point();
  apply_motors();
  auto t1 = timed ? Clock::now() : t0;
  dJointGroupEmpty(contact_group_);
  contact_count_ = 0;
  self_contact_count_ = 0;
  dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space_), reinterpret_cast<dGeomID>(terrain_space_), this,
                 &World::near_callback);
  if (cfg_.self_collision) dSpaceCollide(robot_space_, this, &World::self_callback);
  auto t2 = timed ? Clock::now() : t1;
  for (auto& fb : motor_feedback_) fb.fill(0);
  save_bodies();
  // Step; if a motor drove its joint past its rated speed (it must hold that speed instead) or an unbounded
  // motor row went past its effort (it must be clipped), restore the bodies and step again so fixed.
  for (int pass = 0;; ++pass) {
    {
      ode::ReorderSeedScope scope(&reorder_seed_);
      ode::LcpCacheScope cache(lcp_cache_.get(), cfg_.sparse_lcp);
      ode::SharedMemoryScope memory(world_);
      if (solver_ == Solver::WorldStep) dWorldStep(world_, cfg_.dt);
      else dWorldQuickStep(world_, cfg_.dt);
    }
    if (pass == 4 || !fix_motors()) break;
    restore_bodies();
    for (auto& fb : motor_feedback_) fb.fill(0);
    ++timing_.resteps;
  }
  auto t3 = timed ? Clock::now() : t2;
  if (!check_finite_and_sane()) {
    state_.blown_up = true;
    return;
  }
  read_joints();
  // The motor row's constraint torque on the child body, about the joint axis, is the applied joint torque.
  double power = 0;
  for (size_t j = 0; j < motors_.size(); ++j) {
    const auto* fb = reinterpret_cast<const dJointFeedback*>(motor_feedback_[j].data());
    const double tau = motors_[j].prismatic ? dot3(fb->f1, axis_[j].data()) : dot3(fb->t1, axis_[j].data());
    tau_model_[j] = tau;
    power += std::abs(tau * qd_model_[j]);
  }
  for (size_t k = 0; k < map_.size(); ++k) torque_[k] = tau_model_[map_.model_joint[k]];
  power_acc_ += power;
  state_.energy += power * cfg_.dt;
  accumulate_contacts();
  ++substeps_;
  ++timing_.steps;
  if (timed) {
    auto t4 = Clock::now();
    timing_.control += std::chrono::duration<double>(t1 - t0).count();
    timing_.collision += std::chrono::duration<double>(t2 - t1).count();
    timing_.solver += std::chrono::duration<double>(t3 - t2).count();
    timing_.sensing += std::chrono::duration<double>(t4 - t3).count();
  }
}

void World::save_bodies() {
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    auto& b = saved_[i];
    const dReal* p = dBodyGetPosition(bodies_[i]);
    const dReal* q = dBodyGetQuaternion(bodies_[i]);
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    const dReal* w = dBodyGetAngularVel(bodies_[i]);
    for (int k = 0; k < 3; ++k) b[k] = p[k], b[7 + k] = v[k], b[10 + k] = w[k];
    for (int k = 0; k < 4; ++k) b[3 + k] = q[k];
  }
}

void World::restore_bodies() {
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    const auto& b = saved_[i];
    dBodySetPosition(bodies_[i], b[0], b[1], b[2]);
    dQuaternion q = {b[3], b[4], b[5], b[6]};
    dBodySetQuaternion(bodies_[i], q);
    dBodySetLinearVel(bodies_[i], b[7], b[8], b[9]);
    dBodySetAngularVel(bodies_[i], b[10], b[11], b[12]);
  }
}

// After a step: bounds every unbounded motor that exceeded its effort, and switches every motor that drove its
// joint past its rated speed to holding that speed. True if anything changed (the step must be redone).
bool World::fix_motors() {
  bool any = false;
  for (size_t j = 0; j < motors_.size(); ++j) {
    Motor& mo = motors_[j];
    const auto* fb = reinterpret_cast<const dJointFeedback*>(motor_feedback_[j].data());
    const double tau = mo.prismatic ? dot3(fb->f1, axis_[j].data()) : dot3(fb->t1, axis_[j].data());
    if (mo.predicted) {
      // Holding was a guess: right if the PD at the rated speed (clipped to its effort) pushes outward, and at least
      // as hard as holding took, so that the PD alone would have driven the joint past its rated speed (and been
      // switched to holding after); else this step is the PD's.
      mo.predicted = false;
      const double s = mo.pd_vel > 0 ? 1.0 : -1.0;
      const double pd = std::clamp(mo.pd_gain * (mo.pd_vel - s * mo.max_speed), -mo.effort, mo.effort);
      if (!(s * pd > 0 && s * pd >= s * tau)) {
        mo.holding = false;
        if (mo.prismatic) {
          dJointSetLMotorParam(mo.motor, dParamVel, mo.pd_vel);
          dJointSetLMotorParam(mo.motor, dParamCFM, 1.0 / mo.pd_gain);
        } else {
          dJointSetAMotorParam(mo.motor, dParamVel, mo.pd_vel);
          dJointSetAMotorParam(mo.motor, dParamCFM, 1.0 / mo.pd_gain);
        }
        any = true;
      }
      continue;
    }
    if (mo.unbounded && std::abs(tau) > mo.effort) {
      mo.unbounded = false;
      if (mo.prismatic) dJointSetLMotorParam(mo.motor, dParamFMax, mo.effort);
      else dJointSetAMotorParam(mo.motor, dParamFMax, mo.effort);
      any = true;
    }
    if (mo.max_speed <= 0 || mo.holding) continue;
    const double qd = mo.prismatic ? dJointGetSliderPositionRate(mo.joint) : dJointGetHingeAngleRate(mo.joint);
    if (std::abs(qd) <= mo.max_speed * (1 + 1e-9) || tau * qd <= 0) continue;
    mo.holding = true;
    mo.unbounded = false;
    const double vel = std::copysign(mo.max_speed, qd);
    if (mo.prismatic) {
      dJointSetLMotorParam(mo.motor, dParamVel, vel);
      dJointSetLMotorParam(mo.motor, dParamCFM, 0);
      dJointSetLMotorParam(mo.motor, dParamFMax, mo.effort);
    } else {
      dJointSetAMotorParam(mo.motor, dParamVel, vel);
      dJointSetAMotorParam(mo.motor, dParamCFM, 0);
      dJointSetAMotorParam(mo.motor, dParamFMax, mo.effort);
    }
    any = true;
  }
  return any;
}

void World::accumulate_contacts() {
  // Net force per body: sum the contact forces first, then take the magnitude.
  for (auto& f : net_force_) f = {0, 0, 0};
  for (int i = 0; i < contact_count_; ++i) {
    const auto* fb = reinterpret_cast<const dJointFeedback*>(feedback_[i].data());
    auto& f = net_force_[contact_bodies_[i].body];
    for (int k = 0; k < 3; ++k) f[k] += fb->f1[k];
    touched_[contact_bodies_[i].body] = 1;
  }
  state_.ground_force = {0, 0, 0};
  for (size_t b = 0; b < net_force_.size(); ++b) {
    const auto& f = net_force_[b];
    state_.contact_force[b] = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; ++k) state_.ground_force[k] += f[k];
  }
  state_.contacts = contact_count_;
  state_.self_contacts = self_contact_count_;
}

void World::step() {
  if (state_.blown_up) return;
  power_acc_ = 0;
  substeps_ = 0;
  std::fill(touched_.begin(), touched_.end(), 0);
  for (int s = 0; s < cfg_.decimation; ++s) {
    physics_step();
    if (state_.blown_up) return;  // keep the last good state
  }
  state_.step += 1;
  state_.t = static_cast<double>(state_.step) * cfg_.control_dt();
  sense();
}

void World::sense() {
  State& s = state_;
  dBodyID b = bodies_[base_];
  const robot::Body& body = model_->bodies[base_];
  const dReal* R = dBodyGetRotation(b);
  const dReal* pc = dBodyGetPosition(b);
  const Eigen::Matrix3d Rm = from_ode_rotation(R);
  Vec3 origin = Vec3(pc[0], pc[1], pc[2]) - Rm * body.com;
  dVector3 v;
  dBodyGetPointVel(b, origin.x(), origin.y(), origin.z(), v);
  const dReal* w = dBodyGetAngularVel(b);
  const dReal* q = dBodyGetQuaternion(b);
  Vec3 vw(v[0], v[1], v[2]), ww(w[0], w[1], w[2]);
  Vec3 vb = Rm.transpose() * vw, wb = Rm.transpose() * ww;
  Vec3 gb = Rm.transpose() * Vec3(0, 0, -1);
  const double T = cfg_.control_dt();
  Vec3 acc = (vw - Vec3(prev_base_vel_[0], prev_base_vel_[1], prev_base_vel_[2])) / T + Vec3(0, 0, cfg_.gravity);
  Vec3 accb = Rm.transpose() * acc;
  for (int k = 0; k < 3; ++k) {
    s.base_pos[k] = origin[k];
    s.base_lin_vel[k] = vw[k];
    s.base_ang_vel[k] = ww[k];
    s.base_lin_vel_body[k] = vb[k];
    s.base_ang_vel_body[k] = wb[k];
    s.imu_ang_vel[k] = wb[k];
    s.projected_gravity[k] = gb[k];
    s.imu_lin_acc[k] = accb[k];
    prev_base_vel_[k] = vw[k];
  }
  for (int k = 0; k < 4; ++k) s.base_quat[k] = q[k];
  for (size_t k = 0; k < map_.size(); ++k) {
    s.joint_pos[k] = q_[k];
    s.joint_vel[k] = qdot_[k];
    s.joint_torque[k] = torque_[k];
    s.joint_target[k] = target_[k];
  }
  for (size_t i = 0; i < touched_.size(); ++i) s.body_contact[i] = touched_[i];
  s.power = substeps_ > 0 ? power_acc_ / substeps_ : 0.0;
}

std::array<double, 3> World::com_position() const {
  Vec3 c = Vec3::Zero();
  double m = 0;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    const dReal* p = dBodyGetPosition(bodies_[i]);
    c += body_mass(i) * Vec3(p[0], p[1], p[2]);
    m += body_mass(i);
  }
  c /= m;
  return {c.x(), c.y(), c.z()};
}

std::array<double, 3> World::com_velocity() const {
  Vec3 c = Vec3::Zero();
  double m = 0;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    c += body_mass(i) * Vec3(v[0], v[1], v[2]);
    m += body_mass(i);
  }
  c /= m;
  return {c.x(), c.y(), c.z()};
}

double World::mechanical_energy() const {
  double e = 0;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (!bodies_[i]) continue;
    const robot::Body& b = model_->bodies[i];
    const dReal* p = dBodyGetPosition(bodies_[i]);
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    const dReal* w = dBodyGetAngularVel(bodies_[i]);
    const dReal* R = dBodyGetRotation(bodies_[i]);
    const Eigen::Matrix3d Rm = from_ode_rotation(R);
    Vec3 wv(w[0], w[1], w[2]);
    Vec3 wl = Rm.transpose() * wv;
    const double m = body_mass(i);
    e += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.5 * wl.dot(b.inertia * wl) + m * cfg_.gravity * p[2];
  }
  return e;
}

}  // namespace wh::sim
