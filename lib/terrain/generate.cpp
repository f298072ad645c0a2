// Terrain generation's shared part: the checks and the piece builders (boxes, ramps, noise) grids and courses use.
#include "terrain/generate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/text.hpp"
#include "core/error.hpp"

namespace wh::terrain::detail {

void require_positive(double v, const std::string& what) {
  if (!(std::isfinite(v) && v > 0)) throw UsageError(what + " must be a positive number, got " + number_text(v));
}

// n with value == n * unit up to rounding; a UsageError naming both otherwise.
int64_t whole_multiple(double value, double unit, const std::string& what, const std::string& unit_what) {
  double q = value / unit;
  if (!(q < 1e9)) throw UsageError(what + " " + number_text(value) + " is too large for " + unit_what + " " + number_text(unit));
  double n = std::round(q);
  if (std::abs(q - n) > 1e-6 * std::max(1.0, n))
    throw UsageError(what + " " + number_text(value) + " m is not a whole multiple of " + unit_what + " " + number_text(unit) + " m");
  return static_cast<int64_t>(n);
}

double sign_of(Direction d) { return d == Direction::Down ? -1.0 : 1.0; }

// A solid box over [xa, xb] x [ya, yb] from floor up to top.
Box make_box(double xa, double xb, double ya, double yb, double floor, double top) {
  Box b;
  b.center = {0.5 * (xa + xb), 0.5 * (ya + yb), 0.5 * (floor + top)};
  b.size = {xb - xa, yb - ya, top - floor};
  return b;
}

// Ramp heightfield over nx x ny samples: flat (z0) up to sample i_lo, linear to i_hi, flat beyond.
Heightfield ramp(double x0, double y0, double cell, int nx, int ny, int i_lo, int i_hi, double z0, double sign,
                 double slope_deg) {
  Heightfield hf;
  hf.x0 = x0;
  hf.y0 = y0;
  hf.cell = cell;
  hf.nx = nx;
  hf.ny = ny;
  hf.heights.resize(static_cast<size_t>(nx) * static_cast<size_t>(ny));
  double rise = std::tan(slope_deg * std::numbers::pi / 180.0) * cell;  // per sample
  for (int i = 0; i < nx; ++i) {
    int k = std::clamp(i, i_lo, i_hi) - i_lo;  // samples along the ramp; kinks fall exactly on samples
    float z = static_cast<float>(z0 + sign * k * rise);
    for (int j = 0; j < ny; ++j) hf.heights[static_cast<size_t>(j) * nx + i] = z;
  }
  return hf;
}

// Add uniform noise in [-a, a] drawn on a lattice every `k` samples, bilinearly interpolated (as legged_gym does).
// Lattice nodes at or outside [i_lo, i_hi] are zero and so are samples there: the strips stay exactly flat.
void add_noise(Heightfield& hf, int k, double amplitude, int i_lo, int i_hi, double sign, Rng rng) {
  int mx = (hf.nx - 1 + k - 1) / k + 1, my = (hf.ny - 1 + k - 1) / k + 1;
  mx = std::max(mx, 2);
  my = std::max(my, 2);
  std::vector<double> node(static_cast<size_t>(mx) * my);
  for (int b = 0; b < my; ++b)
    for (int a = 0; a < mx; ++a) {
      double v = rng.uniform(-amplitude, amplitude);
      int i = a * k;
      node[static_cast<size_t>(b) * mx + a] = (i <= i_lo || i >= i_hi) ? 0.0 : v;
    }
  for (int j = 0; j < hf.ny; ++j) {
    int b = std::min(j / k, my - 2);
    double tb = static_cast<double>(j - b * k) / k;
    for (int i = 0; i < hf.nx; ++i) {
      if (i <= i_lo || i >= i_hi) continue;
      int a = std::min(i / k, mx - 2);
      double ta = static_cast<double>(i - a * k) / k;
      auto n = [&](int aa, int bb) { return node[static_cast<size_t>(bb) * mx + aa]; };
      double v = (1 - tb) * ((1 - ta) * n(a, b) + ta * n(a + 1, b)) + tb * ((1 - ta) * n(a, b + 1) + ta * n(a + 1, b + 1));
      float& h = hf.heights[static_cast<size_t>(j) * hf.nx + i];
      h = static_cast<float>(h + sign * v);
    }
  }
}


Cells check_common(double resolution, double strip_length, double step_length, double rough_amplitude,
                   double rough_cell) {
  require_positive(resolution, "the resolution");
  require_positive(strip_length, "the strip length");
  require_positive(step_length, "the step length");
  require_positive(rough_cell, "the rough cell");
  if (!(std::isfinite(rough_amplitude) && rough_amplitude >= 0))
    throw UsageError("the rough amplitude must be a number >= 0, got " + number_text(rough_amplitude));
  Cells c;
  c.strip = static_cast<int>(whole_multiple(strip_length, resolution, "the strip length", "the resolution"));
  c.noise = static_cast<int>(whole_multiple(rough_cell, resolution, "the rough cell", "the resolution"));
  if (c.noise < 1) throw UsageError("the rough cell " + number_text(rough_cell) + " m is smaller than the resolution");
  return c;
}

void fill_settings(TerrainSet& set, double strip, double step, double res, double amp, double cell, uint64_t seed,
                   const LevelTable& levels) {
  set.strip_length = strip;
  set.step_length = step;
  set.resolution = res;
  set.rough_amplitude = amp;
  set.rough_cell = cell;
  set.seed = seed;
  set.levels = levels.levels;
}

// Terrain-specific per-piece parameters from the level table.
void set_level_params(Piece& p, const Level& l, double rough_amplitude) {
  if (p.type == Type::Stairs) p.step_height = l.step_height;
  if (p.type == Type::Slope) p.slope_deg = l.smooth_slope_deg;
  if (p.type == Type::Rough) {
    p.slope_deg = l.rough_slope_deg;
    p.rough_amplitude = rough_amplitude;
  }
}

}  // namespace wh::terrain::detail
