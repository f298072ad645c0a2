// Top-view PNG previews of ground height: the pixels (viz/png.cpp makes the file around them).
#include "terrain/preview.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "io/output_file.hpp"
#include "terrain/terrain.hpp"
#include "viz/png.hpp"

namespace wh::terrain {

Rgb height_colour(double t) {
  // Deep blue (low) through teal, green and sand to near white (high): readable in print and for most colour vision.
  static constexpr std::array<Rgb, 5> kRamp{{{35, 55, 140}, {35, 150, 165}, {105, 185, 80}, {225, 195, 105}, {250, 248, 240}}};
  if (!(t >= 0)) t = 0;
  if (t > 1) t = 1;
  double f = t * (kRamp.size() - 1);
  size_t k = std::min(static_cast<size_t>(f), kRamp.size() - 2);
  double w = f - static_cast<double>(k);
  Rgb c{};
  for (size_t ch = 0; ch < 3; ++ch)
    c[ch] = static_cast<uint8_t>(std::lround((1 - w) * kRamp[k][ch] + w * kRamp[k + 1][ch]));
  return c;
}

void write_preview(const TerrainSet& set, const std::string& path, double pixel) {
  if (!(std::isfinite(pixel) && pixel > 0)) throw UsageError("the preview pixel size must be a positive number of metres");
  if (set.pieces.empty()) throw Error(path + ": nothing to preview: the terrain has no pieces");
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double xmin = kInf, ymin = kInf, xmax = -kInf, ymax = -kInf, zmin = kInf, zmax = -kInf;
  for (const Piece& p : set.pieces) {
    xmin = std::min(xmin, p.min[0]);
    ymin = std::min(ymin, p.min[1]);
    xmax = std::max(xmax, p.max[0]);
    ymax = std::max(ymax, p.max[1]);
    for (const Box& b : p.boxes) {
      zmin = std::min(zmin, b.top());
      zmax = std::max(zmax, b.top());
    }
    if (p.heightfield) {
      zmin = std::min(zmin, p.heightfield->min_height());
      zmax = std::max(zmax, p.heightfield->max_height());
    }
  }
  const double wx = std::ceil((xmax - xmin) / pixel - 1e-9), wy = std::ceil((ymax - ymin) / pixel - 1e-9);
  if (!(wx * wy <= 64e6)) throw UsageError("the preview would be " + std::to_string(static_cast<long long>(wx)) + " x " +
                                           std::to_string(static_cast<long long>(wy)) + " pixels: use a larger pixel size");
  const int width = std::max(1, static_cast<int>(wx)), height = std::max(1, static_cast<int>(wy));
  const double range = zmax - zmin;

  std::vector<uint8_t> rgb(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
  auto put = [&](int col, int row, Rgb c) {
    if (col < 0 || col >= width || row < 0 || row >= height) return;
    size_t o = (static_cast<size_t>(row) * static_cast<size_t>(width) + static_cast<size_t>(col)) * 3;
    rgb[o] = c[0];
    rgb[o + 1] = c[1];
    rgb[o + 2] = c[2];
  };
  // Image rows run from high y (top) to low y, so the picture is a map with +x right and +y up.
  auto col_of = [&](double x) { return static_cast<int>(std::floor((x - xmin) / pixel)); };
  auto row_of = [&](double y) { return static_cast<int>(std::floor((ymax - y) / pixel)); };

  std::vector<float> ground(static_cast<size_t>(width) * static_cast<size_t>(height), std::numeric_limits<float>::quiet_NaN());
  for (const Piece& p : set.pieces) {
    int c0 = std::max(0, col_of(p.min[0])), c1 = std::min(width - 1, col_of(p.max[0]));
    int r0 = std::max(0, row_of(p.max[1])), r1 = std::min(height - 1, row_of(p.min[1]));
    for (int r = r0; r <= r1; ++r) {
      double y = ymax - (r + 0.5) * pixel;
      for (int c = c0; c <= c1; ++c) {
        double h = p.height_at(xmin + (c + 0.5) * pixel, y);
        if (!std::isfinite(h)) continue;
        float& g = ground[static_cast<size_t>(r) * static_cast<size_t>(width) + static_cast<size_t>(c)];
        if (std::isnan(g) || h > g) g = static_cast<float>(h);
      }
    }
  }
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      float g = ground[static_cast<size_t>(r) * static_cast<size_t>(width) + static_cast<size_t>(c)];
      put(c, r, std::isnan(g) ? kPreviewEmpty : height_colour(range > 1e-9 ? (g - zmin) / range : 0.5));
    }
  // Borders: the pixel rows and columns that each piece's outline passes through.
  for (const Piece& p : set.pieces) {
    int c0 = std::clamp(col_of(p.min[0]), 0, width - 1), c1 = std::clamp(col_of(p.max[0]), 0, width - 1);
    int r0 = std::clamp(row_of(p.max[1]), 0, height - 1), r1 = std::clamp(row_of(p.min[1]), 0, height - 1);
    for (int c = c0; c <= c1; ++c) {
      put(c, r0, kPreviewBorder);
      put(c, r1, kPreviewBorder);
    }
    for (int r = r0; r <= r1; ++r) {
      put(c0, r, kPreviewBorder);
      put(c1, r, kPreviewBorder);
    }
  }
  // Goals: filled discs, at least a few pixels across so a 0.2 m goal stays visible.
  const Goal* last = nullptr;
  for (const Piece& p : set.pieces) {
    if (last && last->center == p.goal.center) continue;
    last = &p.goal;
    double rad = std::max(p.goal.radius, 2.5 * pixel);
    int gc0 = col_of(p.goal.center[0] - rad), gc1 = col_of(p.goal.center[0] + rad);
    int gr0 = row_of(p.goal.center[1] + rad), gr1 = row_of(p.goal.center[1] - rad);
    for (int r = gr0; r <= gr1; ++r)
      for (int c = gc0; c <= gc1; ++c) {
        double dx = xmin + (c + 0.5) * pixel - p.goal.center[0], dy = ymax - (r + 0.5) * pixel - p.goal.center[1];
        if (dx * dx + dy * dy <= rad * rad) put(c, r, kPreviewGoal);
      }
  }
  io::write_file(path, viz::png::encode_rgb(width, height, rgb));
}

}  // namespace wh::terrain
