// The MJCF of a robot model on a Ground, compiled into an mjModel (one lock: MuJoCo's XML loader is not reentrant).
#include "sim/mujoco_model.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "core/error.hpp"
#include "core/text.hpp"

namespace wh::sim {

namespace {

std::string num(double v) { return number_text(v, 17); }

std::string vec3(double x, double y, double z) { return num(x) + " " + num(y) + " " + num(z); }

// pos and quat attributes of a transform (MuJoCo's quaternions are w x y z, as Eigen's coefficients are not).
std::string pose(const robot::Transform& t) {
  const Eigen::Quaterniond q(t.linear());
  const robot::Vec3 p = t.translation();
  return " pos=\"" + vec3(p.x(), p.y(), p.z()) + "\" quat=\"" + num(q.w()) + " " + vec3(q.x(), q.y(), q.z()) + "\"";
}

// One collision shape as a geom, named by its body and its place in the body (geom names must be unique).
std::string geom(const robot::Collision& c, const std::string& body, size_t index) {
  std::string g = "<geom name=\"" + body + "/" + std::to_string(index) + "\"";
  switch (c.type) {
    case robot::GeomType::Box:
      g += " type=\"box\" size=\"" + vec3(c.size.x() / 2, c.size.y() / 2, c.size.z() / 2) + "\"";
      break;
    case robot::GeomType::Cylinder:
      g += " type=\"cylinder\" size=\"" + num(c.radius) + " " + num(c.length / 2) + "\"";
      break;
    case robot::GeomType::Capsule:
      g += " type=\"capsule\" size=\"" + num(c.radius) + " " + num(c.length / 2) + "\"";
      break;
    case robot::GeomType::Sphere:
      g += " type=\"sphere\" size=\"" + num(c.radius) + "\"";
      break;
    case robot::GeomType::Mesh:
      throw Error("engine mujoco: " + body + " has a mesh collision shape, which this engine does not take");
  }
  return g + pose(c.origin) + "/>";
}

// The body b, its joint to its parent (none for the root: free), and every body below it.
// (The joints' armature is their PD row's, h times its gain, as the MuJoCo world sets it each step: the compiled
// model's inverse weights, which scale MuJoCo's constraint softness, are those of the robot it steps.)
void write_body(const robot::Model& m, size_t b, std::string& out, const SimConfig& cfg, const MujocoSettings& s) {
  const robot::Body& body = m.bodies[b];
  if (body.parent_joint < 0) {
    out += "<body name=\"" + body.name + "\"><freejoint name=\"root\"/>";
  } else {
    const robot::Joint& j = m.joints[static_cast<size_t>(body.parent_joint)];
    const double h = cfg.dt;
    const double row = j.effort <= 0 ? 0.0
                       : j.type == robot::JointType::Continuous ? h * cfg.wheel_kp + cfg.wheel_kd
                                                                : h * (h * cfg.leg_kp + cfg.leg_kd);
    out += "<body name=\"" + body.name + "\"" + pose(j.origin) + ">";
    out += "<joint name=\"" + j.name + "\" type=\"" + (j.type == robot::JointType::Prismatic ? "slide" : "hinge") +
           "\" axis=\"" + vec3(j.axis.x(), j.axis.y(), j.axis.z()) + "\" armature=\"" + num(s.armature + row) + "\"";
    if (j.limited && j.type != robot::JointType::Continuous)
      out += " limited=\"true\" range=\"" + num(j.lower) + " " + num(j.upper) + "\"";
    out += "/>";
  }
  const robot::Mat3& I = body.inertia;
  out += "<inertial pos=\"" + vec3(body.com.x(), body.com.y(), body.com.z()) + "\" mass=\"" + num(body.mass) +
         "\" fullinertia=\"" + vec3(I(0, 0), I(1, 1), I(2, 2)) + " " + vec3(I(0, 1), I(0, 2), I(1, 2)) + "\"/>";
  for (size_t c = 0; c < body.collisions.size(); ++c) out += geom(body.collisions[c], body.name, c);
  for (const robot::Joint& j : m.joints)
    if (j.parent == static_cast<int>(b)) write_body(m, static_cast<size_t>(j.child), out, cfg, s);
  out += "</body>";
}

}  // namespace

std::string mujoco_version() { return mj_versionString(); }

std::string mujoco_xml(const robot::Model& robot, const Ground& ground, const SimConfig& cfg,
                       const MujocoSettings& s) {
  std::string assets, terrain;
  for (const terrain::Box& b : ground.boxes())
    terrain += "<geom type=\"box\" pos=\"" + vec3(b.center[0], b.center[1], b.center[2]) + "\" size=\"" +
               vec3(b.size[0] / 2, b.size[1] / 2, b.size[2] / 2) + "\"/>";
  for (size_t i = 0; i < ground.heightfield_count(); ++i) {
    const terrain::Heightfield& h = ground.heightfield(i);
    const double rx = 0.5 * (h.nx - 1) * h.cell, ry = 0.5 * (h.ny - 1) * h.cell;
    const double lo = h.min_height(), span = std::max(h.max_height() - lo, 1e-6);
    // The elevation runs from `lo` (data 0) to lo + span (data 1); 1 m of solid below, as ODE's thickness.
    assets += "<hfield name=\"field" + std::to_string(i) + "\" nrow=\"" + std::to_string(h.ny) + "\" ncol=\"" +
              std::to_string(h.nx) + "\" size=\"" + vec3(rx, ry, span) + " 1\"/>";
    terrain += "<geom type=\"hfield\" hfield=\"field" + std::to_string(i) + "\" pos=\"" +
               vec3(h.x0 + rx, h.y0 + ry, lo) + "\"/>";
  }
  if (ground.plane_z()) terrain += "<geom type=\"plane\" size=\"0 0 1\" pos=\"0 0 " + num(*ground.plane_z()) + "\"/>";

  std::string tree;
  if (robot.fixed_base()) {
    for (const robot::Joint& j : robot.joints)
      if (j.parent == 0) write_body(robot, static_cast<size_t>(j.child), tree, cfg, s);
  } else {
    write_body(robot, 0, tree, cfg, s);
  }
  // Contacts: sliding friction `friction` (set per world), MuJoCo's soft-constraint model with these settings;
  // self-collision as ODE's: every pair of bodies but parent and child (MuJoCo's default filter), or none.
  const std::string solref = num(s.solref_time) + " " + num(s.solref_damping);
  const std::string solimp = num(s.solimp_min) + " " + num(s.solimp_max) + " " + num(s.solimp_width);
  return "<mujoco model=\"" + robot.name + "\"><compiler angle=\"radian\" inertiafromgeom=\"false\"/>"
         "<option timestep=\"" + num(cfg.dt) + "\" gravity=\"0 0 " + num(-cfg.gravity) +
         "\" integrator=\"implicit\" solver=\"Newton\" iterations=\"" + std::to_string(s.iterations) +
         "\" tolerance=\"1e-8\" noslip_iterations=\"" + std::to_string(s.noslip_iterations) + "\" cone=\"" +
         (s.elliptic ? "elliptic" : "pyramidal") + "\"/>"
         "<size njmax=\"1000\" nconmax=\"250\"/>"
         "<default><geom condim=\"" + std::to_string(s.condim) + "\" friction=\"" + num(cfg.friction) + " " +
         num(s.torsional_friction) + " " + num(s.rolling_friction) + "\" solref=\"" + solref + "\" solimp=\"" + solimp +
         "\" contype=\"2\" conaffinity=\"2\"/><joint solreflimit=\"" + num(s.limit_solref_time) + " 1\"/></default>"
         "<asset>" + assets + "</asset><worldbody>" + terrain +
         tree + "</worldbody></mujoco>";
}

MujocoModel compile_mujoco(const robot::Model& robot, const Ground& ground, const SimConfig& cfg,
                           const MujocoSettings& s) {
  static std::mutex lock;
  static std::once_flag handlers;
  std::call_once(handlers, [] {
    // MuJoCo prints warnings (and logs them to a file in the working directory): ours are counted in mjData.
    mju_user_warning = [](const char*) {};
    mju_user_error = [](const char* msg) {
      std::fprintf(stderr, "engine mujoco: %s\n", msg);
      std::exit(1);
    };
  });
  const std::string xml = mujoco_xml(robot, ground, cfg, s);
  MujocoModel out;
  {
    std::lock_guard<std::mutex> guard(lock);
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    if (mj_makeEmptyFileVFS(vfs.get(), "wheely.xml", static_cast<int>(xml.size())) != 0)
      throw Error("engine mujoco: cannot hold the model in memory");
    std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[mj_findFileVFS(vfs.get(), "wheely.xml")]));
    char err[1000] = "";
    mjModel* m = mj_loadXML("wheely.xml", vfs.get(), err, sizeof err);
    mj_deleteVFS(vfs.get());
    if (!m) throw Error(std::string("engine mujoco: ") + err);
    out.model.reset(m, mj_deleteModel);
  }
  mjModel* m = out.model.get();
  for (size_t i = 0; i < ground.heightfield_count(); ++i) {
    const terrain::Heightfield& h = ground.heightfield(i);
    const double lo = h.min_height(), span = std::max(h.max_height() - lo, 1e-6);
    const int id = mj_name2id(m, mjOBJ_HFIELD, ("field" + std::to_string(i)).c_str());
    // MuJoCo's row r lies at y = y0 + r cell and column c at x = x0 + c cell, as our samples.
    for (int r = 0; r < h.ny; ++r)
      for (int c = 0; c < h.nx; ++c)
        m->hfield_data[m->hfield_adr[id] + r * h.nx + c] = static_cast<float>((h.at(c, r) - lo) / span);
  }
  out.body_of.assign(robot.bodies.size(), -1);
  out.robot_of_body.assign(static_cast<size_t>(m->nbody), -1);
  for (size_t b = 0; b < robot.bodies.size(); ++b) {
    if (robot.bodies[b].is_world) continue;
    const int id = mj_name2id(m, mjOBJ_BODY, robot.bodies[b].name.c_str());
    if (id < 0) throw Error("engine mujoco: body " + robot.bodies[b].name + " missing from the compiled model");
    out.body_of[b] = id;
    out.robot_of_body[static_cast<size_t>(id)] = static_cast<int>(b);
  }
  out.dof_of_joint.assign(robot.joints.size(), -1);
  out.qpos_of_joint.assign(robot.joints.size(), -1);
  for (size_t j = 0; j < robot.joints.size(); ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, robot.joints[j].name.c_str());
    if (id < 0) throw Error("engine mujoco: joint " + robot.joints[j].name + " missing from the compiled model");
    out.dof_of_joint[j] = m->jnt_dofadr[id];
    out.qpos_of_joint[j] = m->jnt_qposadr[id];
  }
  if (!robot.fixed_base()) {
    const int root = mj_name2id(m, mjOBJ_JOINT, "root");
    out.free_qpos = m->jnt_qposadr[root];
    out.free_dof = m->jnt_dofadr[root];
  }
  // Terrain geoms (contype 2, conaffinity 2) collide with the robot's (contype 1, conaffinity 2 or 3); the robot's
  // collide with each other (1 & 3) only with self-collision. A contact takes the larger friction of its two geoms:
  // the terrain's is 0, so every contact has its robot geom's (the ground's, times wheel-friction on a wheel).
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = out.robot_of_body[static_cast<size_t>(m->geom_bodyid[g])];
    if (b < 0) {
      for (int k = 0; k < 3; ++k) m->geom_friction[3 * g + k] = 0;
      continue;
    }
    m->geom_contype[g] = 1;
    m->geom_conaffinity[g] = cfg.self_collision ? 3 : 2;
    const int pj = robot.bodies[static_cast<size_t>(b)].parent_joint;
    if (pj >= 0 && robot.joints[static_cast<size_t>(pj)].type == robot::JointType::Continuous)
      out.wheel_geoms.push_back(g);
  }
  for (int g : out.wheel_geoms) m->geom_friction[3 * g] = cfg.friction * s.wheel_friction;
  return out;
}

}  // namespace wh::sim
