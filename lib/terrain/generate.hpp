// What grids (grid.cpp) and courses (course.cpp) share: limits, checks and the piece builders of generate.cpp.
#pragma once
#include <cstdint>
#include <string>

#include "core/rng.hpp"
#include "terrain/terrain.hpp"

namespace wh::terrain::detail {

inline constexpr double kFloorDepth = 1.0;   // boxes reach this far below the lowest ground, so they are solid
inline constexpr double kGoalRadius = 0.1;   // the paper's 0.2 m diameter goal circle
inline constexpr double kSpawnMargin = 0.3;
inline constexpr int kMaxRowsCols = 1000;
inline constexpr int64_t kMaxSamples = int64_t{1} << 26;  // heightfield samples per stream (256 MiB of float32)
inline constexpr int kMaxSteps = 100000;

// UsageError unless v is a finite number > 0.
void require_positive(double v, const std::string& what);
// n with value == n * unit up to rounding; a UsageError naming both otherwise.
int64_t whole_multiple(double value, double unit, const std::string& what, const std::string& unit_what);
// +1 up, -1 down.
double sign_of(Direction d);
// A solid box over [xa, xb] x [ya, yb] from floor up to top.
Box make_box(double xa, double xb, double ya, double yb, double floor, double top);
// Ramp heightfield over nx x ny samples: flat (z0) up to sample i_lo, linear to i_hi, flat beyond.
Heightfield ramp(double x0, double y0, double cell, int nx, int ny, int i_lo, int i_hi, double z0, double sign,
                 double slope_deg);
// Uniform noise in [-a, a] on a lattice every `k` samples, bilinearly interpolated; zero outside (i_lo, i_hi).
void add_noise(Heightfield& hf, int k, double amplitude, int i_lo, int i_hi, double sign, Rng rng);

// Sizes shared by grids and courses, checked once: every length is a whole number of heightfield cells.
struct Cells {
  int strip = 0;  // strip length in cells
  int noise = 0;  // noise lattice step in cells
};

Cells check_common(double resolution, double strip_length, double step_length, double rough_amplitude,
                   double rough_cell);
// The set's generation settings, as its header records them.
void fill_settings(TerrainSet& set, double strip, double step, double res, double amp, double cell, uint64_t seed,
                   const LevelTable& levels);
// Slopes and rough slopes: the types built as heightfield ramps, and their incline at a level, degrees.
inline bool is_ramp(Type t) { return t == Type::Slope || t == Type::Rough; }
inline double ramp_deg(Type t, const Level& l) { return t == Type::Slope ? l.smooth_slope_deg : l.rough_slope_deg; }
// Terrain-specific per-piece parameters from the level table.
void set_level_params(Piece& p, const Level& l, double rough_amplitude);

// Checks a grid's approaches (kinds, lengths) before any tile is made; throws UsageError.
void check_approaches(const GridSpec& s);
// Fills a tile's geometry and approach when its column has one: spawn strip, approach, own terrain, end strip
// along +x. The tile's place, kind, level and spawn are already set.
void build_approach_tile(Piece& p, const GridSpec& s, const Level& lv, Kind approach, const Cells& cells,
                         const Rng& base);

}  // namespace wh::terrain::detail
