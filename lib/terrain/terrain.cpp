// The terrain model: names, ground height queries, records and whole-stream reading and writing.
#include "terrain/terrain.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

#include "core/text.hpp"
#include "io/error.hpp"
#include "io/limits.hpp"

namespace wh::terrain {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Points on a shared face (a riser, a tile border) count as covered by both sides.
constexpr double kEdge = 1e-9;

// An integer field within [lo, hi], or an error naming the field.
int int_in(const io::Fields& f, std::string_view key, int64_t lo, int64_t hi) {
  int64_t v = f.integer(key);
  if (v < lo || v > hi) f.fail(key, "an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  return static_cast<int>(v);
}

// A finite number above zero, or an error naming the field.
double positive(const io::Fields& f, std::string_view key) {
  double v = f.number(key);
  if (!(v > 0)) f.fail(key, "a positive number");
  return v;
}

double non_negative(const io::Fields& f, std::string_view key) {
  double v = f.number(key);
  if (!(v >= 0)) f.fail(key, "a number >= 0");
  return v;
}

std::array<double, 2> vec2(const io::Fields& f, std::string_view key) {
  std::vector<double> v = f.numbers(key, 2);
  return {v[0], v[1]};
}

// An unsigned 64-bit field (seeds), accepting any non-negative msgpack integer.
uint64_t unsigned_field(const io::Fields& f, std::string_view key) {
  const msgpack::object& o = f.get(key);
  if (o.type != msgpack::type::POSITIVE_INTEGER) f.fail(key, "a non-negative integer");
  return o.via.u64;
}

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

// ---------------------------------------------------------------- names

const char* type_name(Type t) {
  switch (t) {
    case Type::Flat: return "flat";
    case Type::Stairs: return "stairs";
    case Type::Slope: return "slope";
    case Type::Rough: return "rough";
  }
  return "flat";
}

const char* direction_name(Direction d) {
  switch (d) {
    case Direction::None: return "none";
    case Direction::Up: return "up";
    case Direction::Down: return "down";
  }
  return "none";
}

Type parse_type(const std::string& s) {
  if (s == "flat") return Type::Flat;
  if (s == "stairs") return Type::Stairs;
  if (s == "slope") return Type::Slope;
  if (s == "rough") return Type::Rough;
  throw UsageError("unknown terrain type '" + s + "': expected flat, stairs, slope or rough");
}

Direction parse_direction(const std::string& s) {
  if (s == "up") return Direction::Up;
  if (s == "down") return Direction::Down;
  if (s == "none") return Direction::None;
  throw UsageError("unknown direction '" + s + "': expected up or down (none for flat)");
}

const std::array<Kind, kKindCount>& all_kinds() {
  static const std::array<Kind, kKindCount> kinds{{{Type::Flat, Direction::None},
                                                   {Type::Stairs, Direction::Up},
                                                   {Type::Stairs, Direction::Down},
                                                   {Type::Slope, Direction::Up},
                                                   {Type::Slope, Direction::Down},
                                                   {Type::Rough, Direction::Up},
                                                   {Type::Rough, Direction::Down}}};
  return kinds;
}

std::string kind_name(Kind k) {
  if (k.type == Type::Flat || k.direction == Direction::None) return type_name(k.type);
  return std::string(type_name(k.type)) + "-" + direction_name(k.direction);
}

int kind_index(Kind k) {
  const auto& kinds = all_kinds();
  const auto it = std::find(kinds.begin(), kinds.end(), k);
  return it == kinds.end() ? -1 : static_cast<int>(it - kinds.begin());
}

Kind parse_kind(const std::string& s) {
  for (const Kind& k : all_kinds())
    if (kind_name(k) == s) return k;
  std::string names;
  for (const Kind& k : all_kinds()) names += (names.empty() ? "" : ", ") + kind_name(k);
  throw UsageError("unknown terrain kind '" + s + "': expected one of " + names);
}

std::vector<Kind> parse_kinds(const std::string& list) {
  std::vector<Kind> out;
  for (const std::string& name : split_list(list)) out.push_back(parse_kind(name));
  return out;
}

std::string kinds_text(const std::vector<Kind>& kinds) {
  std::string out;
  for (const Kind& k : kinds) out += (out.empty() ? "" : ",") + kind_name(k);
  return out;
}

// ---------------------------------------------------------------- geometry queries

double Heightfield::height_at(double x, double y) const {
  if (nx < 1 || ny < 1 || heights.size() != static_cast<size_t>(nx) * static_cast<size_t>(ny)) return kNaN;
  double fx = std::clamp((x - x0) / cell, 0.0, static_cast<double>(nx - 1));
  double fy = std::clamp((y - y0) / cell, 0.0, static_cast<double>(ny - 1));
  int i = std::min(static_cast<int>(fx), std::max(nx - 2, 0));
  int j = std::min(static_cast<int>(fy), std::max(ny - 2, 0));
  double tx = fx - i, ty = fy - j;
  int i1 = std::min(i + 1, nx - 1), j1 = std::min(j + 1, ny - 1);
  double h00 = at(i, j), h10 = at(i1, j), h01 = at(i, j1), h11 = at(i1, j1);
  return (1 - ty) * ((1 - tx) * h00 + tx * h10) + ty * ((1 - tx) * h01 + tx * h11);
}

double Heightfield::min_height() const {
  if (heights.empty()) return kNaN;
  return *std::min_element(heights.begin(), heights.end());
}

double Heightfield::max_height() const {
  if (heights.empty()) return kNaN;
  return *std::max_element(heights.begin(), heights.end());
}

std::array<double, 3> SpawnStrip::sample(Rng& rng) const {
  double lo = min[1] + margin, hi = max[1] - margin;
  double y = hi > lo ? rng.uniform(lo, hi) : 0.5 * (min[1] + max[1]);
  return {0.5 * (min[0] + max[0]), y, z};
}

std::array<double, 3> SpawnStrip::centre() const { return {0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1]), z}; }

double Piece::height_at(double x, double y) const {
  if (!contains(x, y)) return kNaN;
  double best = -std::numeric_limits<double>::infinity();
  for (const Box& b : boxes) {
    if (std::abs(x - b.center[0]) <= 0.5 * b.size[0] + kEdge && std::abs(y - b.center[1]) <= 0.5 * b.size[1] + kEdge)
      best = std::max(best, b.top());
  }
  if (heightfield) {
    const Heightfield& hf = *heightfield;
    if (x >= hf.x0 - kEdge && x <= hf.x1() + kEdge && y >= hf.y0 - kEdge && y <= hf.y1() + kEdge)
      best = std::max(best, hf.height_at(x, y));
  }
  return std::isfinite(best) ? best : kNaN;
}

Kind kind_at(const Piece& p, double x) {
  if (p.approach && x >= p.approach->x0 && x < p.approach->x1) return {p.approach->type, p.approach->direction};
  return {p.type, p.direction};
}

int level_at(const Piece& p, double x) {
  if (p.approach && x >= p.approach->x0 && x < p.approach->x1) return p.approach->level;
  return p.level;
}

const Piece& TerrainSet::tile(int index) const {
  if (index < 0 || index >= static_cast<int>(pieces.size()))
    throw Error("terrain: piece " + std::to_string(index) + " does not exist (the set has " +
                std::to_string(pieces.size()) + ")");
  return pieces[static_cast<size_t>(index)];
}

std::vector<const Piece*> TerrainSet::world(int index) const {
  std::vector<const Piece*> out;
  if (mode == "course") {
    for (const Piece& p : pieces) out.push_back(&p);
  } else if (mode == "courses") {
    for (const Piece& p : pieces)
      if (tile_of(p) == index) out.push_back(&p);
    if (out.empty())
      throw Error("terrain: course tile " + std::to_string(index) + " does not exist (the grid has " +
                  std::to_string(tile_count()) + ")");
  } else {
    out.push_back(&tile(index));
  }
  return out;
}

int TerrainSet::tile_count() const {
  if (mode == "course") return 1;
  if (mode == "courses") return rows * cols;
  return static_cast<int>(pieces.size());
}

const Piece& TerrainSet::start_piece(int index) const {
  if (mode == "grid") return tile(index);
  return *world(index).front();
}

int TerrainSet::tile_of(const Piece& p) const {
  if (mode == "courses") return p.row * cols + p.col;
  return mode == "course" ? 0 : p.index;
}

const Piece& piece_under(const std::vector<const Piece*>& world, double x, double y) {
  const Piece* best = world.front();
  double best_gap = std::numeric_limits<double>::infinity();
  for (const Piece* p : world) {
    if (p->contains(x, y)) return *p;
    const double gap = x < p->min[0] ? p->min[0] - x : x > p->max[0] ? x - p->max[0] : 0.0;
    if (gap < best_gap) {
      best_gap = gap;
      best = p;
    }
  }
  return *best;
}

double TerrainSet::height_at(double x, double y) const {
  double best = -std::numeric_limits<double>::infinity();
  for (const Piece& p : pieces) {
    if (!p.contains(x, y)) continue;
    double h = p.height_at(x, y);
    if (std::isfinite(h)) best = std::max(best, h);
  }
  return std::isfinite(best) ? best : kNaN;
}

// ---------------------------------------------------------------- records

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

// ---------------------------------------------------------------- streams

io::Map header_extra(const TerrainSet& set) {
  io::Map m;
  m.put("mode", set.mode).put("rows", set.rows).put("cols", set.cols);
  if (set.mode == "grid") {
    m.put("type", type_name(set.type)).put("direction", direction_name(set.direction));
    m.put("first_level", set.first_level).put("tile_size", set.tile_size);
    if (!set.approaches.empty())
      m.put("approaches", kinds_text(set.approaches)).put("approach_length", set.approach_length);
  } else if (set.mode == "courses") {
    m.put("first_level", set.first_level).put("course_width", set.course_width);
    m.put("kinds", kinds_text(set.course_kinds)).put("segments", set.course_segments);
    m.put("segment_length", std::vector<double>{set.segment_length[0], set.segment_length[1]});
    m.put("courses", set.tile_courses);
  } else {
    m.put("course", set.course).put("course_width", set.course_width);
  }
  m.put("strip_length", set.strip_length).put("step_length", set.step_length);
  m.put("resolution", set.resolution).put("rough_amplitude", set.rough_amplitude).put("rough_cell", set.rough_cell);
  m.put("seed", set.seed);
  std::vector<io::Map> levels;
  for (const Level& l : set.levels) {
    io::Map row;
    row.put("level", l.level).put("stair_step_height_m", l.step_height);
    row.put("smooth_slope_deg", l.smooth_slope_deg).put("rough_slope_deg", l.rough_slope_deg);
    levels.push_back(row);
  }
  m.put("levels", levels);
  return m;
}

void write_terrain(io::Writer& out, const TerrainSet& set, const std::string& producer, const io::Map& args) {
  io::StreamHeader h;
  h.format = kFormat;
  h.version_major = kFormatMajor;
  h.version_minor = set.approaches.empty() ? kFormatMinor : kFormatMinorApproach;
  h.producer = producer;
  h.args = args;
  h.extra = header_extra(set);
  out.write_header(h);
  for (const Piece& p : set.pieces) out.write(to_record(p));
}

TerrainSet read_terrain(const std::string& path) {
  io::Reader in(path, kFormat, kFormatMajor);
  const io::Fields& h = in.header();
  TerrainSet set;
  set.mode = h.string("mode");
  if (set.mode != "grid" && set.mode != "course" && set.mode != "courses") h.fail("mode", "'grid', 'course' or 'courses'");
  set.rows = int_in(h, "rows", 0, INT_MAX);
  set.cols = int_in(h, "cols", 0, INT_MAX);
  // Settings a reader needs only for information are optional, so other producers can stay small.
  if (h.has("type")) {
    std::string t = h.string("type");
    try {
      set.type = parse_type(t);
    } catch (const UsageError&) {
      h.fail("type", "flat, stairs, slope or rough (got '" + t + "')");
    }
  }
  if (h.has("direction")) {
    std::string d = h.string("direction");
    try {
      set.direction = parse_direction(d);
    } catch (const UsageError&) {
      h.fail("direction", "up, down or none (got '" + d + "')");
    }
  }
  if (h.has("first_level")) set.first_level = int_in(h, "first_level", 1, 1000);
  if (h.has("tile_size")) set.tile_size = positive(h, "tile_size");
  if (h.has("approaches")) {
    const std::string list = h.string("approaches");
    try {
      set.approaches = parse_kinds(list);
    } catch (const UsageError&) {
      h.fail("approaches", "a comma list of terrain kinds such as 'flat,stairs-up' (got '" + list + "')");
    }
    set.approach_length = positive(h, "approach_length");
  }
  if (h.has("course")) set.course = h.string("course");
  if (h.has("course_width")) set.course_width = positive(h, "course_width");
  if (set.mode == "courses") {
    if (set.rows < 1 || set.cols < 1) h.fail("rows", "at least one row and one column of courses");
    if (h.has("kinds")) {
      const std::string list = h.string("kinds");
      try {
        set.course_kinds = parse_kinds(list);
      } catch (const UsageError&) {
        h.fail("kinds", "a comma list of terrain kinds such as 'flat,stairs-up' (got '" + list + "')");
      }
    }
    if (h.has("segments")) set.course_segments = int_in(h, "segments", 1, 100);
    if (h.has("segment_length")) {
      std::vector<double> v = h.numbers("segment_length", 2);
      set.segment_length = {v[0], v[1]};
    }
    if (h.has("courses")) set.tile_courses = h.strings("courses");
  }
  if (h.has("strip_length")) set.strip_length = positive(h, "strip_length");
  if (h.has("step_length")) set.step_length = positive(h, "step_length");
  if (h.has("resolution")) set.resolution = positive(h, "resolution");
  if (h.has("rough_amplitude")) set.rough_amplitude = non_negative(h, "rough_amplitude");
  if (h.has("rough_cell")) set.rough_cell = positive(h, "rough_cell");
  if (h.has("seed")) set.seed = unsigned_field(h, "seed");
  if (h.has("levels")) {
    for (const io::Fields& l : h.maps("levels")) {
      Level row;
      row.level = int_in(l, "level", 1, 1000);
      row.step_height = non_negative(l, "stair_step_height_m");
      row.smooth_slope_deg = non_negative(l, "smooth_slope_deg");
      row.rough_slope_deg = non_negative(l, "rough_slope_deg");
      set.levels.push_back(row);
    }
  }
  size_t boxes = 0;
  while (const io::Fields* f = in.next()) {
    Piece p = from_record(*f);
    int want = static_cast<int>(set.pieces.size());
    if (p.index != want) f->fail("index", std::to_string(want) + " (records come in index order)");
    if (set.mode == "grid" && p.kind != "tile") f->fail("kind", "'tile' in a grid stream");
    if (set.mode != "grid" && p.kind != "segment") f->fail("kind", "'segment' in a course stream");
    if (set.mode == "courses" && (p.row < 0 || p.row >= set.rows || p.col < 0 || p.col >= set.cols))
      f->fail("row", "a tile inside the " + std::to_string(set.rows) + " x " + std::to_string(set.cols) + " grid of courses");
    boxes += p.boxes.size();
    if (boxes > io::kMaxTerrainBoxes)
      f->fail("geometry", "at most " + std::to_string(io::kMaxTerrainBoxes) + " boxes in the whole stream");
    set.pieces.push_back(std::move(p));
  }
  if (set.mode == "grid" && static_cast<int64_t>(set.pieces.size()) != int64_t{set.rows} * set.cols)
    throw Error(in.name() + ": " + std::to_string(set.pieces.size()) + " tiles, expected rows * cols = " +
                std::to_string(int64_t{set.rows} * set.cols));
  if (set.mode == "courses") {
    // Every tile needs its pieces, and its first one must be where its episodes start.
    std::vector<int> first(static_cast<size_t>(set.rows) * set.cols, -1);
    for (const Piece& p : set.pieces) {
      int& f = first[static_cast<size_t>(set.tile_of(p))];
      if (f < 0) f = p.index;
      if (f == p.index && p.role != "spawn")
        throw Error(in.name() + ": piece " + std::to_string(p.index) + ": expected the spawn segment first in its tile");
    }
    for (size_t t = 0; t < first.size(); ++t)
      if (first[t] < 0) throw Error(in.name() + ": course tile " + std::to_string(t) + " has no segments");
    if (!set.tile_courses.empty() && set.tile_courses.size() != first.size())
      h.fail("courses", std::to_string(first.size()) + " course specs, one a tile");
  }
  return set;
}

}  // namespace wh::terrain
