// Junction tiles: a grid tile whose own terrain is preceded by an approach of another kind (GridSpec::approaches).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/text.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "terrain/generate.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain::detail {

namespace {

// One stretch of a junction tile along x: its kind, its cells [c0, c1] and its heights at both ends.
struct Section {
  Type type = Type::Flat;
  Direction direction = Direction::None;
  int c0 = 0, c1 = 0;
  double z0 = 0, z1 = 0;
  double step_height = 0;  // stairs
  double rise = 0;         // slope and rough: height gained per heightfield cell, m
  int steps = 0;           // stairs
  bool in_field = false;   // built in the heightfield (slopes, rough, and flats joined to them), else boxes
};

}  // namespace

void check_approaches(const GridSpec& s) {
  if (s.approaches.empty()) return;
  if (!(std::isfinite(s.approach_length) && s.approach_length > 0))
    throw BadValue("approach-length", number_text(s.approach_length), "expected a positive length in metres");
  whole_multiple(s.approach_length, s.resolution, "the approach length", "the resolution");
  const double own = s.tile_size - 2 * s.strip_length - s.approach_length;
  if (!(own >= s.resolution - 1e-9))
    throw BadValue("approach-length", number_text(s.approach_length), "leaves no room for the tile's own terrain (" +
                   number_text(s.tile_size - 2 * s.strip_length) + " m between the strips)");
  const Kind tile{s.type, s.direction};
  for (const Kind& k : s.approaches) {
    if (k == tile) throw BadValue("approach", kind_name(k), "is the tiles' own kind: expected other kinds");
    if (k.type == Type::Stairs)
      whole_multiple(s.approach_length, s.step_length, "the approach length", "the step length");
  }
  if (s.type == Type::Stairs) whole_multiple(own, s.step_length, "the tile's own stairs (" + number_text(own) + " m)", "the step length");
}

void build_approach_tile(Piece& p, const GridSpec& s, const Level& lv, Kind approach, const Cells& cells,
                         const Rng& base) {
  const double res = s.resolution, x0 = p.origin[0], y0 = p.origin[1];
  const int strip = cells.strip;
  const int tile = static_cast<int>(std::lround(s.tile_size / res));
  const int a_cells = static_cast<int>(std::lround(s.approach_length / res));
  const int step_cells = static_cast<int>(std::lround(s.step_length / res));

  // Spawn strip, approach, own terrain, end strip; each starts at the height the one before ends.
  Section sec[4];
  sec[0] = {Type::Flat, Direction::None, 0, strip};
  sec[1] = {approach.type, approach.direction, strip, strip + a_cells};
  sec[2] = {s.type, s.direction, strip + a_cells, tile - strip};
  sec[3] = {Type::Flat, Direction::None, tile - strip, tile};
  double z = 0;
  for (Section& c : sec) {
    c.z0 = z;
    const double sign = sign_of(c.direction);
    if (c.type == Type::Stairs) {
      c.step_height = lv.step_height;
      c.steps = (c.c1 - c.c0) / step_cells;
      z += sign * c.steps * c.step_height;
    } else if (is_ramp(c.type)) {
      c.rise = std::tan(ramp_deg(c.type, lv) * std::numbers::pi / 180.0) * res;  // as ramp() computes it
      z += sign * (c.c1 - c.c0) * c.rise;
    }
    c.z1 = z;
    c.in_field = is_ramp(c.type);
  }
  // Flats next to the heightfield are made in it, so one heightfield spans the slopes and their flat ends (three
  // passes reach along any chain of the four sections).
  for (int pass = 0; pass < 3; ++pass)
    for (int k = 0; k < 4; ++k)
      if (sec[k].type == Type::Flat && ((k > 0 && sec[k - 1].in_field) || (k < 3 && sec[k + 1].in_field)))
        sec[k].in_field = true;

  // Boxes share one floor below their lowest top, as in the paper's tiles.
  double lowest = 0;
  for (const Section& c : sec)
    if (!c.in_field) lowest = std::min({lowest, c.z0, c.z1});
  const double floor = lowest - kFloorDepth;
  const double T = s.tile_size;
  p.boxes.clear();
  p.heightfield.reset();
  for (const Section& c : sec) {
    if (c.in_field) continue;
    const double xa = x0 + c.c0 * res, xb = x0 + c.c1 * res;
    if (c.type == Type::Flat) {
      p.boxes.push_back(make_box(xa, xb, y0, y0 + T, floor, c.z0));
    } else {  // stairs
      const double sign = sign_of(c.direction);
      for (int k = 1; k <= c.steps; ++k)
        p.boxes.push_back(make_box(xa + (k - 1) * s.step_length, xa + k * s.step_length, y0, y0 + T, floor,
                                   c.z0 + sign * k * c.step_height));
    }
  }
  int f0 = tile + 1, f1 = -1;
  for (const Section& c : sec)
    if (c.in_field) f0 = std::min(f0, c.c0), f1 = std::max(f1, c.c1);
  if (f1 > f0) {
    Heightfield hf;
    hf.x0 = x0 + f0 * res;
    hf.y0 = y0;
    hf.cell = res;
    hf.nx = f1 - f0 + 1;
    hf.ny = tile + 1;
    hf.heights.resize(static_cast<size_t>(hf.nx) * static_cast<size_t>(hf.ny));
    for (int i = 0; i < hf.nx; ++i) {
      const int g = f0 + i;
      const Section* c = &sec[0];
      for (const Section& t : sec)
        if (t.in_field && g >= t.c0 && g <= t.c1) { c = &t; break; }
      const float h = static_cast<float>(c->z0 + sign_of(c->direction) * (g - c->c0) * c->rise);
      for (int j = 0; j < hf.ny; ++j) hf.heights[static_cast<size_t>(j) * hf.nx + i] = h;
    }
    // Each rough stretch draws its own noise stream from the tile's; the approach's is one more split.
    for (int k = 1; k <= 2; ++k)
      if (sec[k].type == Type::Rough) {
        Rng stream = Rng(base).split(static_cast<uint64_t>(p.index));
        if (k == 1) stream = stream.split(1);
        add_noise(hf, cells.noise, s.rough_amplitude, sec[k].c0 - f0, sec[k].c1 - f0, sign_of(sec[k].direction), stream);
      }
    p.heightfield = std::move(hf);
  }

  Approach a;
  a.type = approach.type;
  a.direction = approach.direction;
  a.level = lv.level;
  a.x0 = x0 + sec[1].c0 * res;
  a.x1 = x0 + sec[1].c1 * res;
  if (a.type == Type::Stairs) a.step_height = lv.step_height;
  if (is_ramp(a.type)) a.slope_deg = ramp_deg(a.type, lv);
  if (a.type == Type::Rough) a.rough_amplitude = s.rough_amplitude;
  p.approach = a;
}

}  // namespace wh::terrain::detail
