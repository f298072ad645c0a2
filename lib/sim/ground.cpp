// Terrain pieces as ODE collision geometry: boxes for stairs and strips, heightfields, or a plane.
#include "sim/ground.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ode/ode.h>

#include "core/error.hpp"
#include "sim/ode_runtime.hpp"

namespace wh::sim {

namespace {

void check_finite(double v, const char* what) {
  if (!std::isfinite(v)) throw Error(std::string("terrain: ") + what + " is not a finite number");
}

}  // namespace

std::shared_ptr<const Ground> Ground::plane(double z) {
  check_finite(z, "plane height");
  std::shared_ptr<Ground> g(new Ground());
  g->plane_z_ = z;
  return g;
}

std::shared_ptr<const Ground> Ground::make(std::vector<terrain::Box> boxes, std::vector<terrain::Heightfield> fields,
                                           std::optional<double> plane_z) {
  return make_owned(std::move(boxes), std::move(fields), plane_z);
}

std::shared_ptr<Ground> Ground::make_owned(std::vector<terrain::Box> boxes, std::vector<terrain::Heightfield> fields,
                                           std::optional<double> plane_z) {
  ode::ensure_initialized();
  std::shared_ptr<Ground> g(new Ground());
  for (const terrain::Box& b : boxes) {
    for (int k = 0; k < 3; ++k) {
      check_finite(b.center[k], "box centre");
      check_finite(b.size[k], "box size");
      if (b.size[k] <= 0) throw Error("terrain: a box has a size that is not positive");
    }
  }
  g->boxes_ = std::move(boxes);
  for (const terrain::Heightfield& h : fields) g->add_field(h);
  if (plane_z) check_finite(*plane_z, "plane height");
  g->plane_z_ = plane_z;
  return g;
}

std::shared_ptr<const Ground> Ground::from_pieces(const std::vector<const terrain::Piece*>& pieces, double floor_depth) {
  std::vector<terrain::Box> boxes;
  std::vector<terrain::Heightfield> fields;
  for (const terrain::Piece* p : pieces) {
    boxes.insert(boxes.end(), p->boxes.begin(), p->boxes.end());
    if (p->heightfield) fields.push_back(*p->heightfield);
  }
  if (boxes.empty() && fields.empty()) throw Error("terrain: the piece has no geometry (no boxes, no heightfield)");
  std::shared_ptr<Ground> g = make_owned(std::move(boxes), std::move(fields), std::nullopt);
  if (floor_depth > 0) g->plane_z_ = g->lowest() - floor_depth;
  return g;
}

std::shared_ptr<const Ground> Ground::from_piece(const terrain::Piece& piece, double floor_depth) {
  return from_pieces({&piece}, floor_depth);
}

void Ground::add_field(const terrain::Heightfield& h) {
  if (h.nx < 2 || h.ny < 2) throw Error("terrain: a heightfield needs at least 2 x 2 samples");
  if (!(h.cell > 0) || !std::isfinite(h.cell)) throw Error("terrain: heightfield cell size must be positive");
  if (h.heights.size() != static_cast<size_t>(h.nx) * static_cast<size_t>(h.ny))
    throw Error("terrain: heightfield has " + std::to_string(h.heights.size()) + " heights, expected nx * ny = " +
                std::to_string(static_cast<size_t>(h.nx) * static_cast<size_t>(h.ny)));
  check_finite(h.x0, "heightfield x0");
  check_finite(h.y0, "heightfield y0");
  Field f;
  f.grid = h;
  f.samples.resize(h.heights.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int j = 0; j < h.ny; ++j) {
    for (int i = 0; i < h.nx; ++i) {
      double z = h.heights[static_cast<size_t>(j) * h.nx + i];
      check_finite(z, "heightfield height");
      // ODE's local z axis maps to world -y (see build), so its first row is our last.
      f.samples[static_cast<size_t>(h.ny - 1 - j) * h.nx + i] = z;
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  fields_.push_back(std::move(f));
  Field& ff = fields_.back();
  ff.data = dGeomHeightfieldDataCreate();
  const double width = (h.nx - 1) * h.cell, depth = (h.ny - 1) * h.cell;
  // Thick enough that a wheel can never tunnel under the surface.
  dGeomHeightfieldDataBuildDouble(ff.data, ff.samples.data(), 0, width, depth, h.nx, h.ny, 1.0, 0.0, 1.0, 0);
  dGeomHeightfieldDataSetBounds(ff.data, lo, hi);
}

Ground::~Ground() {
  for (Field& f : fields_)
    if (f.data) dGeomHeightfieldDataDestroy(f.data);
}

double Ground::lowest() const {
  double lo = std::numeric_limits<double>::infinity();
  for (const terrain::Box& b : boxes_) lo = std::min(lo, b.center[2] + 0.5 * b.size[2]);
  for (const Field& f : fields_)
    for (float z : f.grid.heights) lo = std::min(lo, static_cast<double>(z));
  if (!std::isfinite(lo)) lo = plane_z_.value_or(0.0);
  return lo;
}

double Ground::highest() const {
  double hi = -std::numeric_limits<double>::infinity();
  for (const terrain::Box& b : boxes_) hi = std::max(hi, b.center[2] + 0.5 * b.size[2]);
  for (const Field& f : fields_)
    for (float z : f.grid.heights) hi = std::max(hi, static_cast<double>(z));
  if (!std::isfinite(hi)) hi = plane_z_.value_or(0.0);
  return hi;
}

void Ground::build(dxSpace* space) const {
  for (const terrain::Box& b : boxes_) {
    dGeomID g = dCreateBox(space, b.size[0], b.size[1], b.size[2]);
    dGeomSetPosition(g, b.center[0], b.center[1], b.center[2]);
  }
  for (const Field& f : fields_) {
    const terrain::Heightfield& h = f.grid;
    dGeomID g = dCreateHeightfield(space, f.data, 1);
    // ODE heightfields are y-up in their own frame: local x -> world x, local y -> world z, local z -> world -y.
    dMatrix3 R = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0};
    dGeomSetRotation(g, R);
    dGeomSetPosition(g, h.x0 + 0.5 * (h.nx - 1) * h.cell, h.y0 + 0.5 * (h.ny - 1) * h.cell, 0.0);
  }
  if (plane_z_) dCreatePlane(space, 0, 0, 1, *plane_z_);
}

}  // namespace wh::sim
