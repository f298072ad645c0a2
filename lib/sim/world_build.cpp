// Building the robot in ODE: bodies, masses, collision shapes, joints with their stops, and one motor per joint.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <ode/ode.h>

#include "core/error.hpp"
#include "sim/ode_pose.hpp"
#include "sim/ode_runtime.hpp"
#include "sim/world.hpp"
#include "sim/world_internal.hpp"

namespace wh::sim {

using robot::Transform;
using robot::Vec3;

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

namespace {

// ODE measures hinge angles in (-pi, pi] from the pose the hinge was made in; stops must stay clear of +-pi.
constexpr double kStopMargin = 0.05;

}  // namespace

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
  friction_motors_.assign(m.joints.size(), nullptr);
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
        double lo = std::max(jt.lower - q_ref_[j], -std::numbers::pi + kStopMargin);
        double hi = std::min(jt.upper - q_ref_[j], std::numbers::pi - kStopMargin);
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
    // Its friction (ActuatorErrors): a motor of two rows about the same axis, made here with the joint's own so that
    // its axis is the same bits in every world, and disabled (skipped by the solver) until some joint has friction.
    if (action_of[j] >= 0) {
      dJointID f = mo.prismatic ? dJointCreateLMotor(world_, nullptr) : dJointCreateAMotor(world_, nullptr);
      dJointAttach(f, child, parent);
      if (mo.prismatic) {
        dJointSetLMotorNumAxes(f, 2);
        for (int r = 0; r < 2; ++r) dJointSetLMotorAxis(f, r, 1, axis.x(), axis.y(), axis.z());
      } else {
        dJointSetAMotorMode(f, dAMotorUser);
        dJointSetAMotorNumAxes(f, 2);
        for (int r = 0; r < 2; ++r) dJointSetAMotorAxis(f, r, 1, axis.x(), axis.y(), axis.z());
      }
      dJointDisable(f);
      friction_motors_[j] = f;
    }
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

}  // namespace wh::sim
