// The robot model itself: names of its kinds, inertia of solids, lookups and forward kinematics.
#include "robot/model.hpp"

#include <cctype>
#include <string>

#include "core/error.hpp"

namespace wh::robot {

const char* geom_type_name(GeomType t) {
  switch (t) {
    case GeomType::Box: return "box";
    case GeomType::Cylinder: return "cylinder";
    case GeomType::Sphere: return "sphere";
    case GeomType::Capsule: return "capsule";
    case GeomType::Mesh: return "mesh";
  }
  return "?";
}

const char* joint_type_name(JointType t) {
  switch (t) {
    case JointType::Revolute: return "revolute";
    case JointType::Continuous: return "continuous";
    case JointType::Prismatic: return "prismatic";
  }
  return "?";
}

Mat3 box_inertia(double mass, const Vec3& s) {
  Mat3 I = Mat3::Zero();
  I(0, 0) = mass * (s.y() * s.y() + s.z() * s.z()) / 12.0;
  I(1, 1) = mass * (s.x() * s.x() + s.z() * s.z()) / 12.0;
  I(2, 2) = mass * (s.x() * s.x() + s.y() * s.y()) / 12.0;
  return I;
}

Mat3 cylinder_inertia(double mass, double r, double len) {
  Mat3 I = Mat3::Zero();
  I(0, 0) = I(1, 1) = mass * (3.0 * r * r + len * len) / 12.0;
  I(2, 2) = mass * r * r / 2.0;
  return I;
}

Mat3 sphere_inertia(double mass, double r) { return Mat3::Identity() * (0.4 * mass * r * r); }

double Model::total_mass() const {
  double m = 0;
  for (const Body& b : bodies) m += b.mass;
  return m;
}

bool Model::has_meshes() const {
  for (const Body& b : bodies)
    for (const Collision& c : b.collisions)
      if (c.type == GeomType::Mesh) return true;
  return false;
}

namespace {

std::string loose_name(const std::string& s) {
  std::string out;
  for (char c : s)
    if (c != '_' && c != '-') out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  return out;
}

}  // namespace

int Model::joint_index(const std::string& wanted) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == wanted) return static_cast<int>(i);
  const std::string want = loose_name(wanted);
  for (size_t i = 0; i < joints.size(); ++i)
    if (loose_name(joints[i].name) == want) return static_cast<int>(i);
  return -1;
}

int Model::body_index(const std::string& wanted) const {
  for (size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].name == wanted) return static_cast<int>(i);
    for (const std::string& l : bodies[i].links)
      if (l == wanted) return static_cast<int>(i);
  }
  return -1;
}

int Model::frame_index(const std::string& link) const {
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].link == link) return static_cast<int>(i);
  return -1;
}

void Model::forward_kinematics(const double* q, Transform* out) const {
  out[0] = Transform::Identity();
  for (size_t j = 0; j < joints.size(); ++j) {
    const Joint& jt = joints[j];
    Transform motion = Transform::Identity();
    if (jt.type == JointType::Prismatic)
      motion.translation() = jt.axis * q[j];
    else
      motion.linear() = Eigen::AngleAxisd(q[j], jt.axis).toRotationMatrix();
    out[jt.child] = out[jt.parent] * jt.origin * motion;
  }
}

std::vector<Transform> Model::forward_kinematics(const std::vector<double>& q) const {
  if (q.size() != joints.size())
    throw Error(name + ": forward kinematics needs " + std::to_string(joints.size()) + " joint positions, got " +
                std::to_string(q.size()));
  std::vector<Transform> out(bodies.size(), Transform::Identity());
  forward_kinematics(q.data(), out.data());
  return out;
}

}  // namespace wh::robot
