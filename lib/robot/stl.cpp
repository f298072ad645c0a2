// STL meshes: binary or ASCII STL read into a triangle mesh with shared vertices.
#include "robot/stl.hpp"

#include <cstdint>
#include <cstring>
#include <map>
#include <sstream>

#include "core/text.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "io/input_file.hpp"

namespace wh::robot {

namespace {

struct VertexKey {
  double x, y, z;
  bool operator<(const VertexKey& o) const {
    if (x != o.x) return x < o.x;
    if (y != o.y) return y < o.y;
    return z < o.z;
  }
};

// Adds a vertex, sharing exact duplicates so the mesh has edge adjacency.
int add_vertex(TriMesh& m, std::map<VertexKey, int>& index, const Vec3& v, const std::string& path) {
  if (!v.allFinite()) throw Error(path + ": STL vertex is not a finite number");
  if (v.cwiseAbs().maxCoeff() > kMaxUrdfLength) {
    throw Error(path + ": STL vertex (" + number_text(v.x()) + ", " + number_text(v.y()) + ", " + number_text(v.z()) +
                ") m, scaled, is beyond " + number_text(kMaxUrdfLength) +
                " m, the largest size this loader simulates (docs/formats.md)");
  }
  VertexKey k{v.x(), v.y(), v.z()};
  auto it = index.find(k);
  if (it != index.end()) return it->second;
  int id = static_cast<int>(m.vertices.size() / 3);
  m.vertices.insert(m.vertices.end(), {v.x(), v.y(), v.z()});
  index.emplace(k, id);
  return id;
}

}  // namespace

TriMesh read_stl(const std::string& path, const Vec3& scale) {
  const std::string data = io::read_whole_file(path, "a mesh file");
  TriMesh m;
  m.path = path;
  std::map<VertexKey, int> index;
  bool binary = false;
  uint32_t n = 0;
  if (data.size() >= 84) {
    std::memcpy(&n, data.data() + 80, 4);
    binary = data.size() == 84 + 50ull * n;
  }
  if (binary) {
    for (uint32_t t = 0; t < n; ++t) {
      const char* p = data.data() + 84 + 50ull * t + 12;
      for (int v = 0; v < 3; ++v) {
        float xyz[3];
        std::memcpy(xyz, p + 12 * v, 12);
        Vec3 pt(xyz[0] * scale.x(), xyz[1] * scale.y(), xyz[2] * scale.z());
        m.indices.push_back(add_vertex(m, index, pt, path));
      }
    }
  } else {
    if (data.compare(0, 5, "solid") != 0)
      throw Error(path + ": not an STL file (neither binary of " + std::to_string(data.size()) +
                  " bytes with a matching triangle count, nor ASCII starting with 'solid')");
    std::istringstream in(data);
    std::string tok;
    int in_facet = 0;
    while (in >> tok) {
      if (tok == "vertex") {
        double x, y, z;
        if (!(in >> x >> y >> z)) throw Error(path + ": ASCII STL: 'vertex' not followed by three numbers");
        m.indices.push_back(add_vertex(m, index, Vec3(x * scale.x(), y * scale.y(), z * scale.z()), path));
        ++in_facet;
      } else if (tok == "endfacet") {
        if (in_facet != 3) throw Error(path + ": ASCII STL: a facet with " + std::to_string(in_facet) + " vertices, expected 3");
        in_facet = 0;
      }
    }
    if (in_facet != 0) throw Error(path + ": ASCII STL: truncated facet at the end of the file");
  }
  if (m.indices.empty()) throw Error(path + ": STL file has no triangles");
  return m;
}

}  // namespace wh::robot
