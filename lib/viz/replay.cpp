#include "viz/replay.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "io/error.hpp"
#include "io/json.hpp"
#include "io/output_file.hpp"
#include "io/stream.hpp"
#include "viz/page.hpp"

namespace wh::viz {

namespace {

constexpr const char* kRollout = "wheely.rollout";
constexpr const char* kTrajectory = "wheely.trajectory";
constexpr double kPositionUnit = 1e-4;    // page positions: integers of 0.1 mm
constexpr double kQuaternionScale = 32767;  // page quaternions: int16 of each component times this
constexpr double kHeightUnit = 1e-3;      // page heightfields: integers of 1 mm

// A header field that must be a list of strings.
std::vector<std::string> string_list(const io::Fields& f, const char* key) {
  const msgpack::object& o = f.get(key);
  if (o.type != msgpack::type::ARRAY) f.fail(key, "a list of strings");
  std::vector<std::string> out;
  for (uint32_t i = 0; i < o.via.array.size; ++i) {
    const msgpack::object& e = o.via.array.ptr[i];
    if (e.type != msgpack::type::STR) f.fail(key, "a list of strings");
    out.emplace_back(e.via.str.ptr, e.via.str.size);
  }
  return out;
}

// A field's numbers, each finite, exactly n of them.
std::vector<double> finite_numbers(const io::Fields& f, const char* key, size_t n) {
  std::vector<double> v = f.numbers(key, n);
  for (double x : v)
    if (!std::isfinite(x)) f.fail(key, std::to_string(n) + " finite numbers");
  return v;
}

// Re-throws a generator's usage complaint as bad input in the stream that described the terrain.
template <typename F>
terrain::TerrainSet regenerate(const io::Fields& d, F&& make) {
  try {
    return make();
  } catch (const UsageError& e) {
    throw Error(d.context() + ": header 'terrain' does not describe a terrain terrain-gen makes: " + e.what());
  }
}

}  // namespace

PoseSolver::PoseSolver(const robot::Model& model, const std::vector<std::string>& joint_names, const std::string& stream)
    : model_(model), stream_index_(model.joints.size(), -1) {
  for (size_t i = 0; i < joint_names.size(); ++i) {
    const int j = model.joint_index(joint_names[i]);
    if (j < 0)
      throw Error(stream + ": header 'joint_names': joint '" + joint_names[i] + "' is not a moving joint of robot '" +
                  model.name + "' (" + model.path + ")");
    stream_index_[static_cast<size_t>(j)] = static_cast<int>(i);
  }
  for (size_t j = 0; j < model.joints.size(); ++j)
    if (stream_index_[j] < 0)
      throw Error(stream + ": header 'joint_names': expected every moving joint of robot '" + model.name +
                  "', but '" + model.joints[j].name + "' is missing");
}

std::vector<robot::Transform> PoseSolver::link_poses(const StepPose& s) const {
  std::vector<double> q(model_.joints.size());
  for (size_t j = 0; j < q.size(); ++j) q[j] = s.joint_pos.at(static_cast<size_t>(stream_index_[j]));
  std::vector<robot::Transform> links = model_.forward_kinematics(q);
  robot::Transform base = robot::Transform::Identity();
  if (!model_.fixed_base()) {
    base.translation() = robot::Vec3(s.base_pos[0], s.base_pos[1], s.base_pos[2]);
    base.linear() = Eigen::Quaterniond(s.base_quat[0], s.base_quat[1], s.base_quat[2], s.base_quat[3])
                        .normalized()
                        .toRotationMatrix();
  }
  for (robot::Transform& t : links) t = base * t;
  return links;
}

terrain::TerrainSet terrain_from_description(const io::Fields& d) {
  terrain::LevelTable levels;
  levels.source = d.context() + ": header 'terrain' levels";
  for (const io::Fields& row : d.maps("levels")) {
    terrain::Level l;
    l.level = static_cast<int>(row.integer("level"));
    l.step_height = row.number("stair_step_height_m");
    l.smooth_slope_deg = row.number("smooth_slope_deg");
    l.rough_slope_deg = row.number("rough_slope_deg");
    levels.levels.push_back(l);
  }
  // The settings grids and courses share, under the same names in the description and in both specs.
  auto read_shared = [&](auto& spec) {
    spec.strip_length = d.number("strip_length");
    spec.step_length = d.number("step_length");
    spec.resolution = d.number("resolution");
    spec.rough_amplitude = d.number("rough_amplitude");
    spec.rough_cell = d.number("rough_cell");
    spec.seed = static_cast<uint64_t>(d.integer("seed"));
  };
  const std::string mode = d.string("mode");
  if (mode == "course") {
    return regenerate(d, [&] {
      terrain::CourseSpec spec = terrain::parse_course(d.string("course"));
      spec.width = d.number("course_width");
      read_shared(spec);
      return terrain::generate_course(spec, levels);
    });
  }
  if (mode == "courses") {
    return regenerate(d, [&] {
      terrain::CourseGridSpec spec;
      spec.rows = static_cast<int>(d.integer("rows"));
      spec.cols = static_cast<int>(d.integer("cols"));
      spec.first_level = static_cast<int>(d.integer("first_level"));
      spec.segments = static_cast<int>(d.integer("segments"));
      const std::vector<double> len = d.numbers("segment_length", 2);
      spec.min_length = len[0];
      spec.max_length = len[1];
      spec.kinds = terrain::parse_kinds(d.string("kinds"));
      spec.width = d.number("course_width");
      read_shared(spec);
      return terrain::generate_course_grid(spec, levels);
    });
  }
  if (mode != "grid") d.fail("mode", "'grid', 'course' or 'courses'");
  return regenerate(d, [&] {
    terrain::GridSpec spec;
    spec.type = terrain::parse_type(d.string("type"));
    spec.direction = terrain::parse_direction(d.string("direction"));
    spec.rows = static_cast<int>(d.integer("rows"));
    spec.cols = static_cast<int>(d.integer("cols"));
    spec.first_level = static_cast<int>(d.integer("first_level"));
    spec.tile_size = d.number("tile_size");
    read_shared(spec);
    return terrain::generate_grid(spec, levels);
  });
}

Replay read_replay(const ReplayOptions& o) {
  io::Reader in(o.input, "", 1);
  Replay r;
  r.source = in.name();
  r.format = in.format();
  if (r.format != kRollout && r.format != kTrajectory)
    throw Error(in.name() + ": format '" + r.format + "': expected wheely.rollout or wheely.trajectory");
  const bool rollout = r.format == kRollout;
  const io::Fields& h = in.header();
  r.controller = rollout && h.has("controller") ? h.string("controller") : "wheely-sim";
  if (rollout && h.has("controller_settings")) {
    const io::Fields settings = h.map("controller_settings");
    if (settings.has("kind") && settings.string("kind") == "gate") r.gate_experts = settings.strings("experts");
  }
  if (h.has("control_dt")) r.control_dt = h.number("control_dt");

  r.model = robot::load_urdf(o.robot);
  const char* name_key = rollout ? "robot" : "robot_name";
  if (h.has(name_key) && h.string(name_key) != r.model.name)
    throw Error(in.name() + ": header '" + name_key + "': robot '" + h.string(name_key) + "' is not " + o.robot +
                "'s ('" + r.model.name + "'): give its URDF with --robot");
  const PoseSolver solver(r.model, string_list(h, "joint_names"), in.name());
  const size_t joints = r.model.joints.size();

  // The episode's step records in order, and its summary record (rollout) for the tile and the goal.
  long long episode = o.episode;
  int tile = rollout ? 0 : (h.has("tile") ? static_cast<int>(h.integer("tile")) : 0);
  bool tile_known = !rollout;
  while (const io::Fields* f = in.next()) {
    std::string kind = "step";
    if (rollout) {
      kind = f->string("kind");
      if (kind != "step" && kind != "episode") continue;
    }
    const long long e = f->integer("episode");
    if (episode < 0) episode = e;
    if (e != episode) {
      if (!r.frames.empty()) break;  // streams come in episode order: this episode is over
      continue;
    }
    if (kind == "episode") {
      tile = static_cast<int>(f->integer("tile"));
      tile_known = true;
      if (f->has("goal")) r.goal = f->vec3("goal");
      break;  // a rollout's summary follows its steps
    }
    StepPose p;
    const std::vector<double> pos = finite_numbers(*f, "base_pos", 3);
    const std::vector<double> quat = finite_numbers(*f, "base_quat", 4);
    for (int k = 0; k < 3; ++k) p.base_pos[k] = pos[k];
    for (int k = 0; k < 4; ++k) p.base_quat[k] = quat[k];
    if (std::abs(Eigen::Vector4d(quat[0], quat[1], quat[2], quat[3]).norm() - 1) > 1e-3)
      f->fail("base_quat", "a unit quaternion [w, x, y, z]");
    p.joint_pos = finite_numbers(*f, "joint_pos", joints);
    Frame fr;
    fr.t = f->number("t");
    fr.base_pos = p.base_pos;
    fr.bodies = solver.link_poses(p);
    if (f->has("terrain_kind")) fr.terrain_kind = f->string("terrain_kind");
    else if (f->has("terrain")) fr.terrain_kind = f->string("terrain");
    if (f->has("level")) fr.level = static_cast<int>(f->integer("level"));
    if (f->has("expert")) {
      fr.expert = f->string("expert");
      r.mixture = true;
    }
    if (f->has("selected")) fr.selected = f->string("selected");
    if (!r.gate_experts.empty() && f->has("gate_weights")) {
      fr.gate_weights = f->floats("gate_weights", r.gate_experts.size());
      fr.expert = f->string("gate_top");
      r.mixture = true;
    }
    if (!tile_known && f->has("tile")) tile = static_cast<int>(f->integer("tile"));
    r.frames.push_back(std::move(fr));
  }
  if (r.frames.empty()) {
    if (o.episode >= 0)
      throw Error(in.name() + ": no step records of episode " + std::to_string(o.episode) +
                  ": expected an episode the stream holds (see its episode numbers)");
    throw Error(in.name() + ": no step records: expected a stream with them (rollout or moe-run without "
                "--summary-only, or wheely-sim)");
  }
  r.episode = episode;

  // The ground: the terrain stream given, else what the header describes (rollout) or names (wheely-sim).
  std::optional<terrain::TerrainSet> set;
  if (!o.terrain.empty()) set = terrain::read_terrain(o.terrain);
  else if (rollout && h.has("terrain")) set = terrain_from_description(h.map("terrain"));
  else if (!rollout && h.has("terrain") && h.string("terrain") != "plane") set = terrain::read_terrain(h.string("terrain"));
  if (set) {
    if (set->mode != "course" && (tile < 0 || tile >= set->tile_count()))
      throw Error(in.name() + ": tile " + std::to_string(tile) + " is not in the terrain (" +
                  std::to_string(set->tile_count()) + " tiles): give the stream's own terrain with -t");
    for (const terrain::Piece* p : set->world(tile)) r.ground.push_back(*p);
  }
  if (!rollout && h.has("goal")) {
    const io::Fields g = h.map("goal");
    r.goal = g.vec3("center");
    r.goal_radius = g.number("radius");
  } else if (!r.ground.empty()) {
    if (!r.goal) r.goal = r.ground.front().goal.center;
    r.goal_radius = r.ground.front().goal.radius;
  }
  return r;
}

namespace {

// Text for an HTML element: the characters markup gives meaning to, as entities.
std::string html_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

// A number with a fixed count of decimals (the C locale's point: programs never change the locale).
std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Little-endian signed integers of `bytes` bytes each, for the page's typed arrays.
class Packed {
 public:
  explicit Packed(int bytes) : bytes_(bytes) {}
  // Appends round(v / unit); throws Error naming what when it does not fit.
  void add(double v, double unit, const std::string& what) {
    const double q = std::round(v / unit);
    const double limit = bytes_ == 2 ? 32767.0 : 2147483647.0;
    if (!(std::abs(q) <= limit))
      throw Error(what + " " + fixed(v, 4) + " is beyond what the page stores (" + fixed(limit * unit, 4) + ")");
    auto u = static_cast<uint32_t>(static_cast<int32_t>(q));
    for (int b = 0; b < bytes_; ++b) data_ += static_cast<char>((u >> (8 * b)) & 0xff);
  }
  const std::string& data() const { return data_; }

 private:
  int bytes_;
  std::string data_;
};

// RFC 4648 base64 (atob() reads it).
std::string base64(const std::string& in) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t n = static_cast<uint32_t>(static_cast<unsigned char>(in[i])) << 16;
    if (i + 1 < in.size()) n |= static_cast<uint32_t>(static_cast<unsigned char>(in[i + 1])) << 8;
    if (i + 2 < in.size()) n |= static_cast<unsigned char>(in[i + 2]);
    out += abc[(n >> 18) & 63];
    out += abc[(n >> 12) & 63];
    out += i + 1 < in.size() ? abc[(n >> 6) & 63] : '=';
    out += i + 2 < in.size() ? abc[n & 63] : '=';
  }
  return out;
}

// "[a,b,c]" of fixed-decimal numbers.
template <typename V>
std::string list(const V& v, int decimals) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + fixed(v[i], decimals);
  return s + "]";
}

// A rigid transform as {"p": [x, y, z], "q": [w, x, y, z]}.
std::string pose_json(const robot::Transform& t) {
  const Eigen::Quaterniond q(t.linear());
  const Eigen::Vector3d p = t.translation();
  return "{\"p\":" + list(std::array<double, 3>{p.x(), p.y(), p.z()}, 5) +
         ",\"q\":" + list(std::array<double, 4>{q.w(), q.x(), q.y(), q.z()}, 6) + "}";
}

// One collision shape as the page builds it.
std::string shape_json(const robot::Collision& c) {
  std::string s = "{\"type\":";
  io::json_string(s, robot::geom_type_name(c.type), io::JsonEscape::Html);
  s += ",\"origin\":" + pose_json(c.origin);
  switch (c.type) {
    case robot::GeomType::Box: s += ",\"size\":" + list(std::array<double, 3>{c.size.x(), c.size.y(), c.size.z()}, 5); break;
    case robot::GeomType::Sphere: s += ",\"radius\":" + fixed(c.radius, 5); break;
    case robot::GeomType::Cylinder:
    case robot::GeomType::Capsule: s += ",\"radius\":" + fixed(c.radius, 5) + ",\"length\":" + fixed(c.length, 5); break;
    case robot::GeomType::Mesh:
      s += ",\"vertices\":" + list(c.mesh->vertices, 5) + ",\"indices\":[";
      for (size_t i = 0; i < c.mesh->indices.size(); ++i) s += (i ? "," : "") + std::to_string(c.mesh->indices[i]);
      s += "]";
      break;
  }
  return s + "}";
}

// Index of a label in the page's name table, adding it when new; -1 for none.
int label_index(std::vector<std::string>& names, const std::string& s) {
  if (s.empty()) return -1;
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == s) return static_cast<int>(i);
  names.push_back(s);
  return static_cast<int>(names.size()) - 1;
}

// The page's data: every number the script needs, as one JSON object.
std::string replay_json(const Replay& r) {
  // Drawn bodies: the root (whose pose the camera follows and the probe reports), then every body with shapes.
  std::vector<size_t> drawn{0};
  for (size_t b = 1; b < r.model.bodies.size(); ++b)
    if (!r.model.bodies[b].collisions.empty()) drawn.push_back(b);

  std::string j = "{\"title\":";
  io::json_string(j, r.controller + ", episode " + std::to_string(r.episode) + " (" + r.source + ")",
                  io::JsonEscape::Html);
  j += ",\"controller\":";
  io::json_string(j, r.controller, io::JsonEscape::Html);
  j += ",\"episode\":" + std::to_string(r.episode) + ",\"robot\":";
  io::json_string(j, r.model.name, io::JsonEscape::Html);
  j += ",\"mixture\":" + std::string(r.mixture ? "true" : "false");
  j += ",\"bodies\":[";
  for (size_t k = 0; k < drawn.size(); ++k) {
    const robot::Body& b = r.model.bodies[drawn[k]];
    const bool wheel = b.parent_joint >= 0 && r.model.joints[static_cast<size_t>(b.parent_joint)].type == robot::JointType::Continuous;
    j += k ? ",{\"name\":" : "{\"name\":";
    io::json_string(j, b.name, io::JsonEscape::Html);
    j += ",\"color\":";
    io::json_string(j, drawn[k] == 0 ? "#3b6ea5" : wheel ? "#2b2b2b" : "#e0892b", io::JsonEscape::Html);
    j += ",\"shapes\":[";
    for (size_t s = 0; s < b.collisions.size(); ++s) j += (s ? "," : "") + shape_json(b.collisions[s]);
    j += "]}";
  }
  j += "]";

  // Frames: the root's position (0.1 mm), each drawn body's offset from it (0.1 mm) and its quaternion.
  Packed origin(4), offsets(2), quats(2);
  std::vector<std::string> names;
  std::string times = "[", kinds = "[", levels = "[", experts = "[", selected = "[";
  for (size_t f = 0; f < r.frames.size(); ++f) {
    const Frame& fr = r.frames[f];
    const Eigen::Vector3d o = fr.bodies[0].translation();
    for (int k = 0; k < 3; ++k) origin.add(o[k], kPositionUnit, "the base position");
    for (size_t b : drawn) {
      const Eigen::Vector3d d = fr.bodies[b].translation() - o;
      for (int k = 0; k < 3; ++k) offsets.add(d[k], kPositionUnit, "link " + r.model.bodies[b].name + "'s distance from the base");
      Eigen::Quaterniond q(fr.bodies[b].linear());
      if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign for each rotation, so the bytes do not depend on the path
      for (double c : {q.w(), q.x(), q.y(), q.z()}) quats.add(c * kQuaternionScale, 1, "a quaternion component");
    }
    const char* sep = f ? "," : "";
    times += sep + std::to_string(std::llround(fr.t * 1000));
    kinds += sep + std::to_string(label_index(names, fr.terrain_kind));
    levels += sep + std::to_string(fr.level);
    experts += sep + std::to_string(label_index(names, fr.expert));
    selected += sep + std::to_string(label_index(names, fr.selected));
  }
  j += ",\"frames\":{\"count\":" + std::to_string(r.frames.size()) + ",\"dt\":" + fixed(r.control_dt, 6);
  j += ",\"unit\":" + fixed(kPositionUnit, 6) + ",\"qscale\":" + fixed(kQuaternionScale, 1);
  j += ",\"origin\":\"" + base64(origin.data()) + "\",\"offsets\":\"" + base64(offsets.data()) + "\",\"quats\":\"" +
       base64(quats.data()) + "\"";
  j += ",\"t_ms\":" + times + "],\"kind\":" + kinds + "],\"level\":" + levels + "]";
  j += ",\"expert\":" + experts + "],\"selected\":" + selected + "]";
  if (!r.gate_experts.empty()) {
    // The gate's weights in hundredths, frame after frame, and its experts' names (other pages keep their bytes).
    j += ",\"gate\":[";
    for (size_t f = 0; f < r.frames.size(); ++f)
      for (size_t e = 0; e < r.gate_experts.size(); ++e) {
        const float w = e < r.frames[f].gate_weights.size() ? r.frames[f].gate_weights[e] : 0.f;
        j += (f || e ? "," : "") + std::to_string(std::lround(100.0 * w));
      }
    j += "],\"gate_experts\":[";
    for (size_t e = 0; e < r.gate_experts.size(); ++e) {
      if (e) j += ",";
      io::json_string(j, r.gate_experts[e], io::JsonEscape::Html);
    }
    j += "]";
  }
  j += ",\"names\":[";
  for (size_t i = 0; i < names.size(); ++i) {
    if (i) j += ",";
    io::json_string(j, names[i], io::JsonEscape::Html);
  }
  j += "]}";

  // Ground: each piece's boxes and heightfield (heights in mm).
  j += ",\"ground\":[";
  for (size_t p = 0; p < r.ground.size(); ++p) {
    const terrain::Piece& piece = r.ground[p];
    j += p ? ",{\"type\":" : "{\"type\":";
    io::json_string(j, terrain::type_name(piece.type), io::JsonEscape::Html);
    j += ",\"boxes\":[";
    for (size_t b = 0; b < piece.boxes.size(); ++b) {
      const terrain::Box& box = piece.boxes[b];
      j += (b ? "," : "") + list(std::array<double, 6>{box.center[0], box.center[1], box.center[2], box.size[0],
                                                      box.size[1], box.size[2]}, 4);
    }
    j += "]";
    if (const auto& hf = piece.heightfield) {
      Packed heights(4);
      for (float z : hf->heights) heights.add(z, kHeightUnit, "a terrain height");
      j += ",\"field\":{\"x0\":" + fixed(hf->x0, 4) + ",\"y0\":" + fixed(hf->y0, 4) + ",\"cell\":" + fixed(hf->cell, 4);
      j += ",\"nx\":" + std::to_string(hf->nx) + ",\"ny\":" + std::to_string(hf->ny) + ",\"unit\":" + fixed(kHeightUnit, 4);
      j += ",\"heights\":\"" + base64(heights.data()) + "\"}";
    }
    j += "}";
  }
  j += "]";
  if (r.goal) j += ",\"goal\":{\"center\":" + list(*r.goal, 4) + ",\"radius\":" + fixed(r.goal_radius, 4) + "}";
  return j + "}";
}

// The whole text of a file; throws Error naming it.
std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read " + what);
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw Error(path + ": cannot read " + what);
  return s.str();
}

// A script's text made safe inside <script>: "</script" cannot occur, and "<\/" means the same in any JS literal.
std::string script_safe(std::string s) {
  for (size_t at = s.find("</"); at != std::string::npos; at = s.find("</", at + 3)) s.replace(at, 2, "<\\/");
  return s;
}

}  // namespace

std::string replay_html(const Replay& r, const std::string& three_js) {
  const std::string title = html_text(r.controller + ", episode " + std::to_string(r.episode));
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Wheely replay: " +
                     title + "</title>\n<style>" + page_style() + "</style>\n<script>" + page_error_trap() +
                     "</script>\n</head>\n<body>\n" + page_body() + "\n<script type=\"application/json\" id=\"replay-data\">" +
                     replay_json(r) + "</script>\n<script>" + script_safe(three_js) + "</script>\n<script>" +
                     page_script() + "</script>\n</body>\n</html>\n";
  return html;
}

void write_replay(const ReplayOptions& o) {
  const std::string three = read_text(o.three_js, "three.js (install the Debian package libjs-three, or give --three-js)");
  const Replay r = read_replay(o);
  io::write_file(o.output, replay_html(r, three));
}

}  // namespace wh::viz
