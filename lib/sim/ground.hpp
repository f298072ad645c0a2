// The terrain as ODE collision geometry: stairs and strips as exact boxes, slopes as heightfields, or a plane.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "terrain/terrain.hpp"

struct dxSpace;
struct dxHeightfieldData;

namespace wh::sim {

// Immutable once built. A Ground of boxes or a plane may be shared by every world simulating the same terrain, in
// any thread. A Ground with heightfields must not be shared across threads: worlds built and stepped in several
// threads at once on one heightfield ground did not reproduce their episodes (docs/BENCHMARKS.md), so each
// thread builds its own copy (as eval/rollout.cpp does); within one thread it may be shared.
class Ground {
 public:
  // An infinite plane at height z.
  static std::shared_ptr<const Ground> plane(double z = 0);
  // The geometry of one piece (a grid tile) or several (a course), with a safety floor floor_depth below
  // the lowest point (none if floor_depth <= 0).
  static std::shared_ptr<const Ground> from_pieces(const std::vector<const terrain::Piece*>& pieces, double floor_depth);
  static std::shared_ptr<const Ground> from_piece(const terrain::Piece& piece, double floor_depth);
  // Explicit geometry (tests).
  static std::shared_ptr<const Ground> make(std::vector<terrain::Box> boxes, std::vector<terrain::Heightfield> fields,
                                            std::optional<double> plane_z);

  ~Ground();
  Ground(const Ground&) = delete;
  Ground& operator=(const Ground&) = delete;

  const std::vector<terrain::Box>& boxes() const { return boxes_; }
  size_t heightfield_count() const { return fields_.size(); }
  const terrain::Heightfield& heightfield(size_t i) const { return fields_[i].grid; }
  std::optional<double> plane_z() const { return plane_z_; }
  // Lowest and highest ground point over the boxes' tops and the heightfields (the plane if nothing else).
  double lowest() const;
  double highest() const;
  // Create this geometry (static geoms) in an ODE space.
  void build(dxSpace* space) const;

 private:
  struct Field {
    terrain::Heightfield grid;
    std::vector<double> samples;  // ODE's row order (its local z runs along world -y)
    dxHeightfieldData* data = nullptr;
  };
  Ground() = default;
  static std::shared_ptr<Ground> make_owned(std::vector<terrain::Box> boxes, std::vector<terrain::Heightfield> fields,
                                            std::optional<double> plane_z);
  void add_field(const terrain::Heightfield& h);

  std::vector<terrain::Box> boxes_;
  std::vector<Field> fields_;
  std::optional<double> plane_z_;
};

}  // namespace wh::sim
