// A robot as rigid bodies and joints (loaded from URDF by robot/urdf.hpp): what the simulator builds in ODE.
// Fixed joints are merged into their parent, so every Body here is one rigid body and every Joint moves.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "robot/stl.hpp"

namespace wh::robot {

using Mat3 = Eigen::Matrix3d;
using Transform = Eigen::Isometry3d;

enum class GeomType { Box, Cylinder, Sphere, Capsule, Mesh };
const char* geom_type_name(GeomType t);

// One collision shape. Cylinders and capsules run along their local z axis (as in URDF).
struct Collision {
  GeomType type = GeomType::Box;
  Transform origin = Transform::Identity();  // shape frame in the body's link frame
  Vec3 size = Vec3::Zero();                  // box edge lengths
  double radius = 0;                         // sphere, cylinder, capsule
  double length = 0;                         // cylinder; capsule: between the cap centres
  std::shared_ptr<const TriMesh> mesh;
  std::string link;  // the URDF link it came from (a merged link keeps its own name here)
};

// One rigid body: a URDF link and every link fixed to it. Its frame is the first link's frame.
struct Body {
  std::string name;
  std::vector<std::string> links;  // this link first, then the links merged into it
  double mass = 0;
  Vec3 com = Vec3::Zero();      // centre of mass in the link frame
  Mat3 inertia = Mat3::Zero();  // about the centre of mass, in link-frame axes
  std::vector<Collision> collisions;
  int parent_joint = -1;  // index into Model::joints, -1 for the root
  bool is_world = false;  // a root link named "world": fixed to the ground, not simulated
};

enum class JointType { Revolute, Continuous, Prismatic };
const char* joint_type_name(JointType t);

struct Joint {
  std::string name;
  JointType type = JointType::Revolute;
  int parent = -1, child = -1;                // body indices
  Transform origin = Transform::Identity();   // child link frame at q = 0, in the parent body's link frame
  Vec3 axis = Vec3::UnitX();                  // unit axis in the child link frame
  bool limited = false;
  double lower = 0, upper = 0;                // rad or m (limited joints)
  double effort = 0;                          // N m or N; 0 means passive
  double velocity = 0;                        // rad/s or m/s, from the file (not enforced)
  double damping = 0;                         // URDF <dynamics damping>
};

// Where a URDF link sits: every link, moving or merged into its parent as a frame (an IMU, a camera, a
// base_footprint), is one of these, so sensors and viewers can find it on its body.
struct Frame {
  std::string link;
  int body = 0;                               // index into Model::bodies
  Transform origin = Transform::Identity();   // the link frame in the body's link frame
};

// What a robot file (task/robot_file.hpp) says of the model: which joints fill the action's slots, its default
// pose and the bodies whose ground contact is a fall. A model loaded from a bare URDF has none.
struct RobotSpec {
  std::string file;                 // the robot file, as given
  std::string text;                 // its bytes, as policy files record them
  std::vector<std::string> joints;  // the model's joints in action order: the legs', then the wheels'
  std::vector<double> default_pos;  // one per joint (rad; a wheel's is only its spawn angle)
  size_t legs = 0;                  // joints[0..legs) take position targets, the rest (wheels) velocity targets
  std::vector<std::string> fall_bodies;  // links whose body touching the ground ends an episode as a fall
};

struct Model {
  std::string name;
  std::string path;  // the URDF file
  std::shared_ptr<const RobotSpec> spec;  // from a robot file; null for a bare URDF
  std::vector<Body> bodies;    // bodies[0] is the root; parents come before children
  std::vector<Joint> joints;   // moving joints, in the bodies' (depth-first, by name) order
  std::vector<Frame> frames;   // one per URDF link, in the order the links were reached

  double total_mass() const;
  bool fixed_base() const { return !bodies.empty() && bodies[0].is_world; }
  bool has_meshes() const;
  // Index of a joint or body by name, -1 if absent. Joint lookup ignores '_' and case ("FL_HU" matches "FLHU").
  int joint_index(const std::string& name) const;
  int body_index(const std::string& name) const;
  // Index into frames of a URDF link by its exact name, -1 if absent.
  int frame_index(const std::string& link) const;
  // Link frames of every body in the root's frame for joint positions q (one per joint).
  std::vector<Transform> forward_kinematics(const std::vector<double>& q) const;
  void forward_kinematics(const double* q, Transform* out) const;
};

// Inertia of uniform solids about their centre (cylinder and capsule along z).
Mat3 box_inertia(double mass, const Vec3& size);
Mat3 cylinder_inertia(double mass, double radius, double length);
Mat3 sphere_inertia(double mass, double radius);

}  // namespace wh::robot

// The URDF loader, so that code including this header keeps seeing load_urdf and parse_urdf.
#include "robot/urdf.hpp"
