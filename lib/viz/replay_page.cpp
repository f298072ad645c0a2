// The replay page: a Replay's data as one JSON block (packed frames, shapes, ground), inside the HTML around
// three.js and the player (page.cpp), written atomically.
#include "viz/replay_page.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "io/input_file.hpp"
#include "io/json.hpp"
#include "io/output_file.hpp"
#include "viz/page.hpp"

namespace wh::viz {

namespace {

constexpr double kPositionUnit = 1e-4;    // page positions: integers of 0.1 mm
constexpr double kQuaternionScale = 32767;  // page quaternions: int16 of each component times this
constexpr double kHeightUnit = 1e-3;      // page heightfields: integers of 1 mm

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
  const std::string three = io::read_whole_file(o.three_js, "three.js (install the Debian package libjs-three, or give --three-js)");
  const Replay r = read_replay(o);
  io::write_file(o.output, replay_html(r, three));
}

}  // namespace wh::viz
