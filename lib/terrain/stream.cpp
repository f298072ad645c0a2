// A whole terrain stream: the header's settings (header_extra), writing a set and reading one back with checks
// across its records (order, kinds, tiles, the box limit).
#include <climits>

#include "core/error.hpp"
#include "core/limits.hpp"
#include "terrain/fields.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain {

using namespace detail;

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
  h.version_minor = kFormatMinor;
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
    if (boxes > kMaxTerrainBoxes)
      f->fail("geometry", "at most " + std::to_string(kMaxTerrainBoxes) + " boxes in the whole stream");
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
