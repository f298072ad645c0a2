// URDF loading (urdfdom, with TinyXML for the XML checks): links and joints into a Model of rigid bodies.
#include "robot/urdf.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <locale>
#include <map>
#include <mutex>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include "core/text.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "io/input_file.hpp"
#include "robot/stl.hpp"

namespace wh::robot {

namespace {

// The numeric attributes of URDF elements, how many numbers each holds and the largest magnitude each may have
// (0: any finite number): urdfdom reports a bad one only as "Error reading Attributes.", so they are checked
// first, with the line and element named.
struct NumericAttribute {
  const char* element;
  const char* attribute;
  int count;
  double max = 0;
  const char* unit = "";
};
constexpr double kMass = kMaxUrdfMass, kInertia = kMaxUrdfInertia, kLength = kMaxUrdfLength;
constexpr NumericAttribute kNumericAttributes[] = {
    {"mass", "value", 1, kMass, "kg"},           {"inertia", "ixx", 1, kInertia, "kg m^2"},
    {"inertia", "ixy", 1, kInertia, "kg m^2"},   {"inertia", "ixz", 1, kInertia, "kg m^2"},
    {"inertia", "iyy", 1, kInertia, "kg m^2"},   {"inertia", "iyz", 1, kInertia, "kg m^2"},
    {"inertia", "izz", 1, kInertia, "kg m^2"},   {"origin", "xyz", 3, kLength, "m"},
    {"origin", "rpy", 3},                        {"axis", "xyz", 3},
    {"limit", "lower", 1},                       {"limit", "upper", 1},
    {"limit", "effort", 1},                      {"limit", "velocity", 1},
    {"dynamics", "damping", 1},                  {"dynamics", "friction", 1},
    {"box", "size", 3, kLength, "m"},            {"cylinder", "radius", 1, kLength, "m"},
    {"cylinder", "length", 1, kLength, "m"},     {"capsule", "radius", 1, kLength, "m"},
    {"capsule", "length", 1, kLength, "m"},      {"sphere", "radius", 1, kLength, "m"},
    {"mesh", "scale", 3},
};

// The attributes each shape needs: urdfdom accepted a <box/> without a size and a <geometry/> without a shape, so
// the robot simulated was not the one the file describes.
struct ShapeAttributes {
  const char* element;
  const char* first;
  const char* second;  // nullptr: one attribute
};
constexpr ShapeAttributes kShapes[] = {{"box", "size", nullptr},         {"cylinder", "radius", "length"},
                                       {"capsule", "radius", "length"},  {"sphere", "radius", nullptr},
                                       {"mesh", "filename", nullptr}};

// "NAME: line N: <ELEMENT>", where messages about an element start.
std::string at_line(const std::string& name, const TiXmlElement& e) {
  return name + ": line " + std::to_string(e.Row()) + ": <" + shown(e.ValueStr()) + ">";
}

// Checks one attribute holds `count` finite numbers within its bound; throws naming the line, element and what
// was found.
void check_numbers(const TiXmlElement& e, const NumericAttribute& a, const std::string& name) {
  const char* text = e.Attribute(a.attribute);
  if (!text) return;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  std::string token;
  int n = 0;
  auto where = [&] {
    return name + ": line " + std::to_string(e.Row()) + ": <" + a.element + " " + a.attribute + "=\"" + shown(text) +
           "\">: ";
  };
  while (in >> token) {
    char* end = nullptr;
    double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end) throw Error(where() + "'" + shown(token) + "' is not a number");
    if (!std::isfinite(v)) throw Error(where() + "'" + shown(token) + "' is not a finite number");
    if (a.max > 0 && std::abs(v) > a.max)
      throw Error(where() + "'" + shown(token) + "' is beyond " + number_text(a.max) + " " + a.unit +
                  ", the largest this loader simulates (docs/formats.md)");
    ++n;
  }
  if (n != a.count)
    throw Error(where() + "expected " + std::to_string(a.count) + (a.count == 1 ? " number" : " numbers") + ", got " +
                std::to_string(n));
}

// A link's collision or visual <geometry>: its first element is the shape urdfdom reads, with the attributes that
// size it (or name its mesh). Geometry elsewhere (a <gazebo> block's SDF) is not urdfdom's, nor checked.
void check_geometry(const TiXmlElement& g, const std::string& name) {
  const TiXmlElement* shape = g.FirstChildElement();
  const ShapeAttributes* kind = nullptr;
  for (const ShapeAttributes& s : kShapes)
    if (shape && shape->ValueStr() == s.element) kind = &s;
  if (!kind)
    throw Error(at_line(name, g) + ": no shape: expected one of <box>, <cylinder>, <capsule>, <sphere> or <mesh> " +
                "as its first element");
  for (const char* attribute : {kind->first, kind->second})
    if (attribute && !shape->Attribute(attribute))
      throw Error(at_line(name, *shape) + ": no '" + attribute + "' attribute: expected <" + kind->element + " " +
                  kind->first + (kind->second ? std::string("=... ") + kind->second : std::string()) + "=...>");
}

// Whether e is <TAG> with a parent <PARENT>.
bool is_under(const TiXmlElement& e, const char* tag, const char* parent) {
  const TiXmlNode* p = e.Parent();
  return e.ValueStr() == tag && p && p->ToElement() && p->ValueStr() == parent;
}

void check_elements(const TiXmlElement& e, const std::string& name) {
  if (e.ValueStr().rfind("xacro:", 0) == 0)
    throw Error(at_line(name, e) + ": a xacro file, not a URDF: expand it first (xacro FILE.urdf.xacro > FILE.urdf)");
  for (const NumericAttribute& a : kNumericAttributes)
    if (e.ValueStr() == a.element) check_numbers(e, a, name);
  const TiXmlElement* up = e.Parent() ? e.Parent()->ToElement() : nullptr;
  if (e.ValueStr() == "geometry" && up && (is_under(*up, "collision", "link") || is_under(*up, "visual", "link")))
    check_geometry(e, name);
  // urdfdom drops a link's <collision> or <visual> without a <geometry>, and the link would collide with nothing.
  if ((is_under(e, "collision", "link") || is_under(e, "visual", "link")) && !e.FirstChildElement("geometry"))
    throw Error(at_line(name, e) + ": no <geometry>: expected a <geometry> holding one of <box>, <cylinder>, " +
                "<capsule>, <sphere> or <mesh>");
  for (const TiXmlElement* c = e.FirstChildElement(); c; c = c->NextSiblingElement()) check_elements(*c, name);
}

// Refuses elements nested deeper than kMaxUrdfDepth before TinyXML (which recurses once a level, parsing and
// freeing) sees them. Tags are told apart as TinyXML tells them (comments, CDATA, declarations and quoted
// attribute values skipped); any other '<' counts as an element, so the count is never below TinyXML's depth.
void check_depth(const std::string& xml, const std::string& name) {
  int depth = 0, line = 1;
  size_t i = 0;
  // Moves i to `to`, counting the lines passed.
  auto advance = [&](size_t to) {
    to = std::min(to, xml.size());
    line += static_cast<int>(std::count(xml.begin() + static_cast<long>(i), xml.begin() + static_cast<long>(to), '\n'));
    i = to;
  };
  // Moves i past the next `end` (or to the end of the text).
  auto skip_past = [&](const char* end) {
    const size_t e = xml.find(end, i);
    advance(e == std::string::npos ? xml.size() : e + std::strlen(end));
  };
  while (i < xml.size()) {
    const size_t lt = xml.find('<', i);
    if (lt == std::string::npos) break;
    advance(lt);
    if (xml.compare(i, 4, "<!--") == 0) { skip_past("-->"); continue; }
    if (xml.compare(i, 9, "<![CDATA[") == 0) { skip_past("]]>"); continue; }
    if (xml.compare(i, 2, "<?") == 0 || xml.compare(i, 2, "<!") == 0) { skip_past(">"); continue; }
    const bool closing = xml.compare(i, 2, "</") == 0;
    size_t end = i + 1;
    char quote = 0;
    while (end < xml.size() && (quote || xml[end] != '>')) {
      if (quote && xml[end] == quote) quote = 0;
      else if (!quote && !closing && (xml[end] == '"' || xml[end] == '\'')) quote = xml[end];
      ++end;
    }
    const bool self_closing = end < xml.size() && xml[end - 1] == '/';
    if (closing) {
      depth = std::max(0, depth - 1);
    } else if (!self_closing && ++depth > kMaxUrdfDepth) {
      throw Error(name + ": line " + std::to_string(line) + ": elements nested more than " +
                  std::to_string(kMaxUrdfDepth) + " deep: not a robot this loader reads (a URDF nests about 5)");
    }
    advance(end + 1);
  }
}

// The joints' tree, as urdfdom will read it (each <joint> under <robot>: its <parent link> and <child link>), before
// urdfdom builds it: a link that is the child of two joints, or joints that form a cycle, are refused here, as
// urdfdom links each parent to its children by shared pointers, and a cycle among them is never freed (it leaked
// whether urdfdom then failed or the loader refused the tree).
void check_joint_tree(const TiXmlElement& robot, const std::string& name) {
  std::map<std::string, std::string> parent_of, joint_of;  // child link -> its parent link, and the joint between
  for (const TiXmlElement* j = robot.FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* joint = j->Attribute("name");
    const char* from = parent ? parent->Attribute("link") : nullptr;
    const char* to = child ? child->Attribute("link") : nullptr;
    if (!joint || !from || !to) continue;  // urdfdom names what is missing
    if (std::string(from) == to)
      throw Error(name + ": joint '" + shown(joint) + "': its child is its parent, link '" + shown(to) +
                  "': the joints form a cycle");
    auto [it, first] = joint_of.emplace(to, joint);
    if (!first)
      throw Error(name + ": link '" + shown(to) + "' has two parents (joints '" + shown(it->second) + "' and '" +
                  shown(joint) + "'): a URDF is a tree, each link the child of one joint");
    parent_of.emplace(to, from);
  }
  // Each link has one parent at most: going up from any link ends at a root unless it comes round.
  std::map<std::string, int> state;  // 1: on the way up from the link being walked; 2: ends at a root
  for (const auto& [start, unused] : parent_of) {
    std::string at = start;
    while (state[at] == 0) {
      state[at] = 1;
      auto up = parent_of.find(at);
      if (up == parent_of.end()) break;
      at = up->second;
    }
    if (state[at] == 1 && parent_of.count(at))
      throw Error(name + ": joint '" + shown(joint_of.at(at)) + "': its child, link '" + shown(at) +
                  "', is above its parent: the joints form a cycle");
    for (at = start; state[at] == 1; at = parent_of.count(at) ? parent_of.at(at) : at) state[at] = 2;
  }
}

// A URDF is UTF-8 text: TinyXML steps over a character by its first byte's length, so a sequence cut short (at the
// end, a fuzzed file) read past the text's end, and a stray byte swallowed the '<' after it.
void check_text(const std::string& xml, const std::string& name) {
  const size_t bad = std::min(utf8_error(xml), xml.find('\0'));
  if (bad == std::string::npos) return;
  char byte[8];
  std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(xml[bad]));
  throw Error(name + ": line " + std::to_string(1 + std::count(xml.begin(), xml.begin() + static_cast<long>(bad), '\n')) +
              ": byte " + byte + (xml[bad] == '\0' ? " (NUL)" : "") + " is not UTF-8 text: expected a URDF in UTF-8");
}

// Parses the XML first: a malformed document or a bad number is reported with its line, not urdfdom's words.
void check_xml(const std::string& xml, const std::string& name) {
  check_text(xml, name);
  check_depth(xml, name);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error())
    throw Error(name + ": line " + std::to_string(doc.ErrorRow()) + ", column " + std::to_string(doc.ErrorCol()) +
                ": malformed XML (" + doc.ErrorDesc() + ")");
  const TiXmlElement* root = doc.RootElement();
  if (!root || root->ValueStr() != "robot") throw Error(name + ": expected a <robot> element at the top of the URDF");
  check_elements(*root, name);
  check_joint_tree(*root, name);
}

// Collects urdfdom's console messages so a parse failure becomes one line naming the problem.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

// urdfdom has no capsule; rename <capsule> to <cylinder> (same attributes) and remember where each one was.
struct CapsuleSite {
  std::string link;
  int collision = 0;  // index among the link's <collision> elements
};

std::string rewrite_capsules(const std::string& xml, std::vector<CapsuleSite>& sites) {
  std::string out;
  out.reserve(xml.size() + 64);
  std::string link;
  int collision_count = 0;
  bool in_collision = false;
  size_t i = 0;
  while (i < xml.size()) {
    if (xml[i] != '<') {
      out.push_back(xml[i++]);
      continue;
    }
    auto skip_to = [&](const char* end) {
      size_t e = xml.find(end, i);
      e = (e == std::string::npos) ? xml.size() : e + std::strlen(end);
      out.append(xml, i, e - i);
      i = e;
    };
    if (xml.compare(i, 4, "<!--") == 0) { skip_to("-->"); continue; }
    if (xml.compare(i, 9, "<![CDATA[") == 0) { skip_to("]]>"); continue; }
    if (xml.compare(i, 2, "<?") == 0 || xml.compare(i, 2, "<!") == 0) { skip_to(">"); continue; }
    size_t end = i + 1;
    char quote = 0;
    while (end < xml.size() && (quote || xml[end] != '>')) {
      if (quote && xml[end] == quote) quote = 0;
      else if (!quote && (xml[end] == '"' || xml[end] == '\'')) quote = xml[end];
      ++end;
    }
    std::string tag = xml.substr(i, std::min(end + 1, xml.size()) - i);
    bool closing = tag.size() > 1 && tag[1] == '/';
    size_t ns = closing ? 2 : 1, ne = ns;
    while (ne < tag.size() && !std::isspace(static_cast<unsigned char>(tag[ne])) && tag[ne] != '>' && tag[ne] != '/') ++ne;
    std::string name = tag.substr(ns, ne - ns);
    bool self_closing = tag.size() >= 2 && tag[tag.size() - 2] == '/';
    if (name == "link" && !closing) {
      size_t a = tag.find("name");
      link.clear();
      if (a != std::string::npos) {
        size_t q1 = tag.find_first_of("\"'", a);
        if (q1 != std::string::npos) {
          size_t q2 = tag.find(tag[q1], q1 + 1);
          if (q2 != std::string::npos) link = tag.substr(q1 + 1, q2 - q1 - 1);
        }
      }
      collision_count = 0;
    } else if (name == "collision") {
      if (!closing) {
        in_collision = !self_closing;
        ++collision_count;
      } else {
        in_collision = false;
      }
    } else if (name == "capsule") {
      if (!closing && in_collision) sites.push_back({link, collision_count - 1});
      tag.replace(ns, ne - ns, "cylinder");
    }
    out += tag;
    i = end + 1;
  }
  return out;
}

Transform to_transform(const urdf::Pose& p) {
  Transform t = Transform::Identity();
  Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  if (!std::isfinite(q.norm()) || q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  return t;
}

bool finite_pose(const urdf::Pose& p) {
  return std::isfinite(p.position.x) && std::isfinite(p.position.y) && std::isfinite(p.position.z) &&
         std::isfinite(p.rotation.x) && std::isfinite(p.rotation.y) && std::isfinite(p.rotation.z) &&
         std::isfinite(p.rotation.w);
}

// Checks that an inertia tensor obeys the triangle inequality and is positive definite, or, for one part of a
// body (a link fixed to others), positive semidefinite: a point mass or a thin rod is a sound part.
void check_inertia(const Mat3& I, const std::string& where, bool part = false) {
  if (!I.allFinite()) throw Error(where + ": inertia has a value that is not a finite number");
  Eigen::SelfAdjointEigenSolver<Mat3> es(I);
  Vec3 e = es.eigenvalues();
  auto moments = [&] { return " (principal moments " + number_text(e[0]) + ", " + number_text(e[1]) + ", " + number_text(e[2]) + ")"; };
  if (part && e.minCoeff() < -1e-12 * std::max(1.0, e.cwiseAbs().maxCoeff()))
    throw Error(where + ": inertia has a negative principal moment" + moments());
  if (!part && e.minCoeff() <= 0) throw Error(where + ": inertia is not positive definite" + moments());
  const double tol = 1e-6 * e.maxCoeff();
  if (e[0] + e[1] < e[2] - tol)
    throw Error(where + ": inertia is physically impossible (principal moments " + number_text(e[0]) + " + " + number_text(e[1]) +
                " < " + number_text(e[2]) + ")");
}

class Builder {
 public:
  Builder(const urdf::ModelInterface& urdf, std::string base_dir, std::string name, const LoadOptions& opt,
          const std::vector<CapsuleSite>& capsules)
      : urdf_(urdf), base_dir_(std::move(base_dir)), name_(std::move(name)), opt_(opt), capsules_(capsules),
        package_dirs_(package_search_path(opt)) {}

  Model build() {
    Model m;
    model_ = &m;
    m.name = urdf_.getName();
    m.path = name_;
    urdf::LinkConstSharedPtr root = urdf_.getRoot();
    if (!root) throw Error(name_ + ": the URDF has no root link");
    Body rb;
    rb.name = root->name;
    rb.is_world = root->name == "world";
    m.bodies.push_back(rb);
    reached_by_.emplace(root->name, "");
    merge_link(0, *root, Transform::Identity());
    finish_bodies();
    return m;
  }

 private:
  struct MassPart {
    double m;
    Vec3 c;
    Mat3 I;
  };

  std::string where_link(const std::string& link) const { return name_ + ": link '" + shown(link) + "'"; }
  std::string where_joint(const std::string& joint) const { return name_ + ": joint '" + shown(joint) + "'"; }

  // Adds one URDF link (its mass, shapes and children) to body b, with the link frame at t in b's frame.
  void merge_link(int b, const urdf::Link& link, const Transform& t) {
    Model& m = *model_;
    if (static_cast<int>(parts_.size()) <= b) parts_.resize(b + 1);
    m.bodies[b].links.push_back(link.name);
    const bool world = m.bodies[b].is_world;
    m.frames.push_back({link.name, b, t});
    if (link.inertial && !massless_frame(*link.inertial, link.name)) {
      const urdf::Inertial& in = *link.inertial;
      if (world) throw Error(where_link(link.name) + ": the fixed 'world' link cannot have an <inertial>");
      if (!finite_pose(in.origin)) throw Error(where_link(link.name) + ": inertial origin is not finite");
      Mat3 I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      check_inertia(I, where_link(link.name), true);
      Transform ti = t * to_transform(in.origin);
      Mat3 R = ti.linear();
      parts_[b].push_back({in.mass, ti.translation(), R * I * R.transpose()});
    }
    int ci = 0;
    for (const urdf::CollisionSharedPtr& col : link.collision_array) {
      if (!col || !col->geometry) throw Error(where_link(link.name) + ": collision without geometry");
      if (world) throw Error(where_link(link.name) + ": the fixed 'world' link cannot have a <collision>");
      if (!finite_pose(col->origin)) throw Error(where_link(link.name) + ": collision origin is not finite");
      Collision c;
      c.link = link.name;
      c.origin = t * to_transform(col->origin);
      fill_geometry(c, *col->geometry, link.name, is_capsule(link.name, ci));
      m.bodies[b].collisions.push_back(std::move(c));
      ++ci;
    }
    std::vector<urdf::JointSharedPtr> children = link.child_joints;
    std::sort(children.begin(), children.end(),
              [](const urdf::JointSharedPtr& a, const urdf::JointSharedPtr& c) { return a->name < c->name; });
    for (const urdf::JointSharedPtr& jp : children) add_joint(b, *jp, t);
  }

  // True for an <inertial> of mass 0 and inertia 0 (an IMU or sensor frame, as many ROS files write it): the
  // link is only a frame. Any other mass must be positive.
  bool massless_frame(const urdf::Inertial& in, const std::string& link) const {
    if (!std::isfinite(in.mass)) throw Error(where_link(link) + ": mass is not a finite number");
    if (in.mass > 0) return false;
    if (in.mass < 0) throw Error(where_link(link) + ": mass must be positive, got " + number_text(in.mass));
    for (double v : {in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz})
      if (v != 0)
        throw Error(where_link(link) + ": mass 0 with a non-zero inertia (a massless frame has all six inertia "
                    "values 0; otherwise the mass must be positive)");
    return true;
  }

  bool is_capsule(const std::string& link, int index) const {
    for (const CapsuleSite& s : capsules_)
      if (s.link == link && s.collision == index) return true;
    return false;
  }

  void fill_geometry(Collision& c, const urdf::Geometry& g, const std::string& link, bool capsule) {
    const std::string where = where_link(link) + ": collision";
    auto positive = [&](double v, const char* what) {
      if (!std::isfinite(v) || v <= 0) throw Error(where + " " + what + " must be a positive number, got " + number_text(v));
    };
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        positive(b.dim.x, "box size x");
        positive(b.dim.y, "box size y");
        positive(b.dim.z, "box size z");
        c.type = GeomType::Box;
        c.size = Vec3(b.dim.x, b.dim.y, b.dim.z);
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(g);
        positive(s.radius, "sphere radius");
        c.type = GeomType::Sphere;
        c.radius = s.radius;
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& s = static_cast<const urdf::Cylinder&>(g);
        c.type = capsule ? GeomType::Capsule : GeomType::Cylinder;
        positive(s.radius, capsule ? "capsule radius" : "cylinder radius");
        if (capsule) {
          if (!std::isfinite(s.length) || s.length < 0)
            throw Error(where + " capsule length must be zero or positive, got " + number_text(s.length));
        } else {
          positive(s.length, "cylinder length");
        }
        c.radius = s.radius;
        c.length = s.length;
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& s = static_cast<const urdf::Mesh&>(g);
        if (!opt_.allow_meshes)
          throw Error(where + " is a mesh ('" + s.filename + "'); meshes are not allowed here (use primitive shapes)");
        positive(s.scale.x, "mesh scale x");
        positive(s.scale.y, "mesh scale y");
        positive(s.scale.z, "mesh scale z");
        std::string file = s.filename;
        std::filesystem::path p;
        if (file.rfind("package://", 0) == 0) {
          try {
            p = resolve_package_uri(file, package_dirs_);
          } catch (const Error& e) {
            throw Error(where + " mesh " + e.what());
          }
        } else {
          if (file.rfind("file://", 0) == 0) file = file.substr(7);
          p = file;
          if (p.is_relative()) p = std::filesystem::path(base_dir_) / p;
        }
        std::string ext = p.extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
        if (ext != ".stl")
          throw Error(where + " mesh '" + s.filename + "': only STL meshes are supported, got '" + ext + "'");
        std::error_code ec;
        if (!std::filesystem::is_regular_file(p, ec))
          throw Error(where + " mesh '" + s.filename + "': file not found (" + p.lexically_normal().string() + ")");
        std::string key = p.lexically_normal().string() + "|" + number_text(s.scale.x) + "," + number_text(s.scale.y) + "," + number_text(s.scale.z);
        auto it = meshes_.find(key);
        if (it == meshes_.end())
          it = meshes_.emplace(key, std::make_shared<TriMesh>(read_stl(p.lexically_normal().string(),
                                                                       Vec3(s.scale.x, s.scale.y, s.scale.z)))).first;
        c.type = GeomType::Mesh;
        c.mesh = it->second;
        break;
      }
      default:
        throw Error(where + " has an unsupported geometry type");
    }
  }

  void add_joint(int parent_body, const urdf::Joint& j, const Transform& t_link) {
    Model& m = *model_;
    const std::string where = where_joint(j.name);
    if (!finite_pose(j.parent_to_joint_origin_transform)) throw Error(where + ": origin is not finite");
    if (j.mimic) throw Error(where + ": <mimic> is not supported");
    urdf::LinkConstSharedPtr child = urdf_.getLink(j.child_link_name);
    if (!child) throw Error(where + ": child link '" + j.child_link_name + "' does not exist");
    reach(j, *child);
    Transform origin = t_link * to_transform(j.parent_to_joint_origin_transform);
    if (j.type == urdf::Joint::FIXED) {
      if (m.bodies[parent_body].is_world)
        throw Error(where + ": a fixed joint to 'world' is not supported (attach the first moving joint to 'world')");
      merge_link(parent_body, *child, origin);
      return;
    }
    Joint out;
    out.name = j.name;
    switch (j.type) {
      case urdf::Joint::REVOLUTE: out.type = JointType::Revolute; break;
      case urdf::Joint::CONTINUOUS: out.type = JointType::Continuous; break;
      case urdf::Joint::PRISMATIC: out.type = JointType::Prismatic; break;
      case urdf::Joint::FLOATING: throw Error(where + ": type 'floating' is not supported");
      case urdf::Joint::PLANAR: throw Error(where + ": type 'planar' is not supported");
      default: throw Error(where + ": unknown joint type");
    }
    Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9) throw Error(where + ": axis must be a non-zero finite vector");
    out.axis = axis.normalized();
    out.origin = origin;
    if (j.limits) {
      const urdf::JointLimits& l = *j.limits;
      if (!std::isfinite(l.effort) || l.effort < 0) throw Error(where + ": limit effort must be zero or positive, got " + number_text(l.effort));
      if (!std::isfinite(l.velocity) || l.velocity < 0)
        throw Error(where + ": limit velocity must be zero or positive, got " + number_text(l.velocity));
      out.effort = l.effort;
      out.velocity = l.velocity;
      if (out.type != JointType::Continuous) {
        if (!std::isfinite(l.lower) || !std::isfinite(l.upper))
          throw Error(where + ": limits lower/upper must be finite numbers");
        if (l.lower > l.upper)
          throw Error(where + ": limit lower " + number_text(l.lower) + " is above upper " + number_text(l.upper));
        if (out.type == JointType::Prismatic && std::max(std::abs(l.lower), std::abs(l.upper)) > kMaxUrdfLength)
          throw Error(where + ": limits lower " + number_text(l.lower) + ", upper " + number_text(l.upper) + ": a slider's travel is " +
                      "at most " + number_text(kMaxUrdfLength) + " m each way here (docs/formats.md)");
        out.limited = true;
        out.lower = l.lower;
        out.upper = l.upper;
      }
    } else if (out.type != JointType::Continuous) {
      throw Error(where + ": " + joint_type_name(out.type) + " joint without <limit>");
    }
    if (j.dynamics) {
      if (!std::isfinite(j.dynamics->damping) || j.dynamics->damping < 0)
        throw Error(where + ": dynamics damping must be zero or positive, got " + number_text(j.dynamics->damping));
      if (j.dynamics->friction != 0)
        throw Error(where + ": dynamics friction " + number_text(j.dynamics->friction) + " is not supported (only 0)");
      out.damping = j.dynamics->damping;
    }
    Body b;
    b.name = child->name;
    b.parent_joint = static_cast<int>(m.joints.size());
    out.parent = parent_body;
    out.child = static_cast<int>(m.bodies.size());
    m.bodies.push_back(b);
    m.joints.push_back(out);
    merge_link(out.child, *child, Transform::Identity());
  }

  // Each link is reached once, from its one parent: a second parent or a cycle would recurse without end
  // (check_joint_tree refuses both before urdfdom reads the file; this keeps the walk finite whatever it is given).
  void reach(const urdf::Joint& j, const urdf::Link& child) {
    auto [it, first] = reached_by_.emplace(child.name, j.name);
    if (first) {
      if (reached_by_.size() > kMaxUrdfLinks)
        throw Error(name_ + ": more than " + std::to_string(kMaxUrdfLinks) + " links: not a robot this loader simulates");
      return;
    }
    if (it->second.empty())
      throw Error(where_joint(j.name) + ": its child is the root link '" + child.name + "': the joints form a cycle");
    throw Error(where_link(child.name) + " has two parents (joints '" + it->second + "' and '" + j.name +
                "'): a URDF is a tree, each link the child of one joint");
  }

  // Combines each body's mass parts into one mass, centre and inertia, and checks the result.
  void finish_bodies() {
    Model& m = *model_;
    parts_.resize(m.bodies.size());
    for (size_t b = 0; b < m.bodies.size(); ++b) {
      Body& body = m.bodies[b];
      if (body.is_world) continue;
      double mass = 0;
      Vec3 c = Vec3::Zero();
      for (const MassPart& p : parts_[b]) {
        mass += p.m;
        c += p.m * p.c;
      }
      if (mass <= 0)
        throw Error(where_link(body.name) + ": no mass (no <inertial>, and nothing with mass is fixed to it): " +
                    (body.parent_joint < 0 ? std::string("the root") : "moved by joint '" + m.joints[body.parent_joint].name + "', it") +
                    " is a rigid body and needs mass (a massless link can only be fixed to one with mass)");
      if (mass < kMinUrdfBodyMass)
        throw Error(where_link(body.name) + ": mass " + number_text(mass) + " kg is below " + number_text(kMinUrdfBodyMass) +
                    " kg, the lightest moving body this loader simulates (docs/formats.md)");
      c /= mass;
      Mat3 I = Mat3::Zero();
      for (const MassPart& p : parts_[b]) {
        Vec3 d = p.c - c;
        I += p.I + p.m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
      }
      check_inertia(I, where_link(body.name));
      if (const double least = Eigen::SelfAdjointEigenSolver<Mat3>(I).eigenvalues().minCoeff();
          least < kMinUrdfBodyInertia)
        throw Error(where_link(body.name) + ": inertia has a principal moment of " + number_text(least) + " kg m^2, below " +
                    number_text(kMinUrdfBodyInertia) + " kg m^2, the least this loader simulates (docs/formats.md)");
      body.mass = mass;
      body.com = c;
      body.inertia = I;
    }
    if (m.bodies[0].is_world && m.joints.empty()) throw Error(name_ + ": 'world' root with nothing attached to it");
  }

  const urdf::ModelInterface& urdf_;
  std::string base_dir_, name_;
  LoadOptions opt_;
  const std::vector<CapsuleSite>& capsules_;
  std::vector<std::string> package_dirs_;
  Model* model_ = nullptr;
  std::vector<std::vector<MassPart>> parts_;
  std::map<std::string, std::shared_ptr<TriMesh>> meshes_;
  std::map<std::string, std::string> reached_by_;  // link -> the joint that reached it ("" for the root)
};

std::mutex g_urdf_mutex;  // console_bridge's handler is process-wide

}  // namespace

std::vector<std::string> package_search_path(const LoadOptions& options) {
  std::vector<std::string> dirs = options.package_paths;
  const char* env = options.ros_package_path ? std::getenv("ROS_PACKAGE_PATH") : nullptr;
  if (env)
    for (const std::string& dir : split_list(env, ':'))
      if (!dir.empty()) dirs.push_back(dir);
  return dirs;
}

std::string resolve_package_uri(const std::string& uri, const std::vector<std::string>& dirs) {
  const std::string scheme = "package://";
  const size_t slash = uri.find('/', scheme.size());
  if (uri.rfind(scheme, 0) != 0 || slash == std::string::npos || slash == scheme.size() || slash + 1 == uri.size())
    throw Error("'" + uri + "': expected package://PACKAGE/PATH");
  const std::string package = uri.substr(scheme.size(), slash - scheme.size());
  const std::string rest = uri.substr(slash + 1);
  std::error_code ec;
  for (const std::string& dir : dirs) {
    const std::filesystem::path d = std::filesystem::path(dir).lexically_normal();
    std::vector<std::filesystem::path> roots = {d / package, d / "share" / package};
    if (d.filename() == package || (d.filename().empty() && d.parent_path().filename() == package)) roots.push_back(d);
    for (const std::filesystem::path& root : roots)
      if (std::filesystem::is_directory(root, ec)) return (root / rest).lexically_normal().string();
  }
  std::string searched;
  for (const std::string& dir : dirs) searched += (searched.empty() ? "" : ":") + dir;
  throw Error("'" + uri + "': package '" + package + "' not found " +
              (dirs.empty() ? std::string("(no package directories: give --package-path DIR or set ROS_PACKAGE_PATH)")
                            : "in " + searched + " (looked for DIR/" + package + ", DIR/share/" + package +
                                  " and a DIR named " + package + ")"));
}

Model parse_urdf(const std::string& xml, const std::string& base_dir, const std::string& name, const LoadOptions& options) {
  check_xml(xml, name);
  std::vector<CapsuleSite> capsules;
  std::string text = rewrite_capsules(xml, capsules);
  urdf::ModelInterfaceSharedPtr urdf;
  std::string urdf_error;
  {
    std::lock_guard<std::mutex> lock(g_urdf_mutex);
    CaptureHandler handler;
    console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
    console_bridge::useOutputHandler(&handler);
    try {
      urdf = urdf::parseURDF(text);
    } catch (const std::exception& e) {
      if (handler.first_error.empty()) handler.first_error = e.what();
      urdf.reset();
    }
    console_bridge::useOutputHandler(previous);
    urdf_error = handler.first_error;
  }
  if (!urdf) {
    std::string msg = urdf_error.empty() ? std::string("not a valid URDF document") : urdf_error;
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    while (!msg.empty() && std::isspace(static_cast<unsigned char>(msg.back()))) msg.pop_back();
    throw Error(name + ": " + msg);
  }
  return Builder(*urdf, base_dir, name, options, capsules).build();
}

Model load_urdf(const std::string& path, const LoadOptions& options) {
  const std::string xml = io::read_whole_file(path, "a URDF file");
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  return parse_urdf(xml, dir, path, options);
}

}  // namespace wh::robot
