// One terrain piece as a stream record and back: to_record writes every field, from_record checks every one.
#include <climits>
#include <cmath>

#include "core/error.hpp"
#include "terrain/fields.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

using namespace detail;

namespace {

// The geometry's boxes: six finite numbers each, sizes above zero.
std::vector<Box> read_boxes(const io::Fields& g) {
  const msgpack::object& o = g.get("boxes");
  if (o.type != msgpack::type::ARRAY) g.fail("boxes", "an array of boxes [cx,cy,cz,sx,sy,sz]");
  std::vector<Box> boxes;
  boxes.reserve(o.via.array.size);
  for (uint32_t b = 0; b < o.via.array.size; ++b) {
    const msgpack::object& e = o.via.array.ptr[b];
    std::string which = "box " + std::to_string(b);
    if (e.type != msgpack::type::ARRAY || e.via.array.size != 6)
      g.fail("boxes", "boxes of 6 numbers [cx,cy,cz,sx,sy,sz] (" + which + " is not)");
    Box box;
    for (uint32_t k = 0; k < 6; ++k) {
      const msgpack::object& n = e.via.array.ptr[k];
      if (!io::is_number(n)) g.fail("boxes", "boxes of 6 numbers (" + which + " has a non-number)");
      double v = io::as_number(n);
      if (!std::isfinite(v)) g.fail("boxes", "finite numbers (" + which + " is not)");
      if (k < 3) box.center[k] = v;
      else box.size[k - 3] = v;
    }
    if (!(box.size[0] > 0 && box.size[1] > 0 && box.size[2] > 0))
      g.fail("boxes", "positive box sizes (" + which + " is not)");
    boxes.push_back(box);
  }
  return boxes;
}

// The geometry's heightfield: its grid within the sample limit, and finite float32 heights.
Heightfield read_heightfield(const io::Fields& h) {
  Heightfield hf;
  hf.x0 = h.number("x0");
  hf.y0 = h.number("y0");
  hf.cell = positive(h, "cell");
  hf.nx = int_in(h, "nx", 2, 1 << 24);
  hf.ny = int_in(h, "ny", 2, 1 << 24);
  int64_t n = int64_t{hf.nx} * int64_t{hf.ny};
  if (n > (int64_t{1} << 26)) h.fail("ny", "nx * ny at most 2^26 samples");
  hf.heights = h.floats("heights", static_cast<size_t>(n));
  for (float v : hf.heights)
    if (!std::isfinite(v)) h.fail("heights", "heights that fit a float32");
  return hf;
}

}  // namespace

io::Map to_record(const Piece& p) {
  io::Map m;
  m.put("kind", p.kind).put("index", p.index).put("row", p.row).put("col", p.col);
  m.put("origin", p.origin).put("min", p.min).put("max", p.max);
  m.put("type", type_name(p.type)).put("direction", direction_name(p.direction)).put("level", p.level);
  if (p.kind == "segment") m.put("role", p.role);
  if (p.type == Type::Stairs) m.put("step_height", p.step_height);
  if (p.type == Type::Slope || p.type == Type::Rough) m.put("slope_deg", p.slope_deg);
  if (p.type == Type::Rough) m.put("rough_amplitude", p.rough_amplitude);
  if (p.approach) {
    const Approach& a = *p.approach;
    io::Map am;
    am.put("type", type_name(a.type)).put("direction", direction_name(a.direction)).put("level", a.level);
    am.put("x0", a.x0).put("x1", a.x1);
    if (a.type == Type::Stairs) am.put("step_height", a.step_height);
    if (a.type == Type::Slope || a.type == Type::Rough) am.put("slope_deg", a.slope_deg);
    if (a.type == Type::Rough) am.put("rough_amplitude", a.rough_amplitude);
    m.put("approach", am);
  }

  io::Map goal;
  goal.put("center", p.goal.center).put("radius", p.goal.radius);
  m.put("goal", goal);
  io::Map spawn;
  spawn.put("min", p.spawn.min).put("max", p.spawn.max).put("z", p.spawn.z);
  spawn.put("heading", p.spawn.heading).put("margin", p.spawn.margin);
  m.put("spawn", spawn);

  io::Map geometry;
  std::vector<std::array<double, 6>> boxes;
  boxes.reserve(p.boxes.size());
  for (const Box& b : p.boxes) boxes.push_back({b.center[0], b.center[1], b.center[2], b.size[0], b.size[1], b.size[2]});
  geometry.put("boxes", boxes);
  if (p.heightfield) {
    const Heightfield& hf = *p.heightfield;
    io::Map h;
    h.put("x0", hf.x0).put("y0", hf.y0).put("cell", hf.cell).put("nx", hf.nx).put("ny", hf.ny);
    h.put("heights", hf.heights);
    geometry.put("heightfield", h);
  }
  m.put("geometry", geometry);
  return m;
}

Piece from_record(const io::Fields& f) {
  Piece p;
  p.kind = f.string("kind");
  if (p.kind != "tile" && p.kind != "segment") f.fail("kind", "'tile' or 'segment'");
  p.index = int_in(f, "index", 0, INT_MAX);
  p.row = int_in(f, "row", 0, INT_MAX);
  p.col = int_in(f, "col", 0, INT_MAX);
  p.origin = f.vec3("origin");
  p.min = vec2(f, "min");
  p.max = vec2(f, "max");
  if (!(p.max[0] > p.min[0] && p.max[1] > p.min[1])) f.fail("max", "a corner above and right of 'min'");
  std::string type = f.string("type");
  try {
    p.type = parse_type(type);
  } catch (const UsageError&) {
    f.fail("type", "flat, stairs, slope or rough (got '" + type + "')");
  }
  std::string direction = f.string("direction");
  if (direction == "up") p.direction = Direction::Up;
  else if (direction == "down") p.direction = Direction::Down;
  else if (direction == "none") p.direction = Direction::None;
  else f.fail("direction", "up, down or none (got '" + direction + "')");
  if ((p.type == Type::Flat) != (p.direction == Direction::None))
    f.fail("direction", p.type == Type::Flat ? "'none' for flat terrain" : "'up' or 'down' for this terrain type");
  p.level = int_in(f, "level", 1, 1000);
  if (p.kind == "segment") {
    p.role = f.string("role");
    if (p.role != "spawn" && p.role != "course" && p.role != "end") f.fail("role", "spawn, course or end");
  }
  if (p.type == Type::Stairs) p.step_height = non_negative(f, "step_height");
  if (p.type == Type::Slope || p.type == Type::Rough) {
    p.slope_deg = f.number("slope_deg");
    if (!(p.slope_deg >= 0 && p.slope_deg < 90)) f.fail("slope_deg", "an angle in [0, 90) degrees");
  }
  if (p.type == Type::Rough) p.rough_amplitude = non_negative(f, "rough_amplitude");
  if (f.has("approach")) {
    io::Fields af = f.map("approach");
    Approach a;
    const std::string kind = af.string("type") + (af.string("direction") == "none" ? "" : "-" + af.string("direction"));
    try {
      const Kind k = parse_kind(kind);
      a.type = k.type;
      a.direction = k.direction;
    } catch (const UsageError&) {
      af.fail("type", "a terrain kind's type and direction (got '" + kind + "')");
    }
    a.level = int_in(af, "level", 1, 1000);
    a.x0 = af.number("x0");
    a.x1 = af.number("x1");
    if (!(a.x0 >= p.min[0] && a.x1 > a.x0 && a.x1 <= p.max[0])) af.fail("x1", "an approach inside the tile, x0 < x1");
    if (a.type == Type::Stairs) a.step_height = non_negative(af, "step_height");
    if (a.type == Type::Slope || a.type == Type::Rough) {
      a.slope_deg = af.number("slope_deg");
      if (!(a.slope_deg >= 0 && a.slope_deg < 90)) af.fail("slope_deg", "an angle in [0, 90) degrees");
    }
    if (a.type == Type::Rough) a.rough_amplitude = non_negative(af, "rough_amplitude");
    p.approach = a;
  }

  io::Fields goal = f.map("goal");
  p.goal.center = goal.vec3("center");
  p.goal.radius = positive(goal, "radius");
  io::Fields spawn = f.map("spawn");
  p.spawn.min = vec2(spawn, "min");
  p.spawn.max = vec2(spawn, "max");
  if (!(p.spawn.max[0] > p.spawn.min[0] && p.spawn.max[1] > p.spawn.min[1]))
    spawn.fail("max", "a corner above and right of 'min'");
  p.spawn.z = spawn.number("z");
  p.spawn.heading = spawn.number("heading");
  p.spawn.margin = non_negative(spawn, "margin");
  if (2 * p.spawn.margin >= p.spawn.max[1] - p.spawn.min[1]) spawn.fail("margin", "less than half the strip's width");

  io::Fields geometry = f.map("geometry");
  p.boxes = read_boxes(geometry);
  if (const msgpack::object* h = geometry.find("heightfield"); h && h->type != msgpack::type::NIL)
    p.heightfield = read_heightfield(geometry.map("heightfield"));
  if (p.boxes.empty() && !p.heightfield) geometry.fail("boxes", "at least one box, or a heightfield");
  return p;
}

}  // namespace wh::terrain
