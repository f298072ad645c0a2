// STL meshes for collision shapes: a triangle mesh in metres and the reader of binary and ASCII STL files.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace wh::robot {

using Vec3 = Eigen::Vector3d;

// A triangle mesh (from STL), vertices in metres in the mesh's own frame, scale applied.
struct TriMesh {
  std::string path;
  std::vector<double> vertices;  // x y z per vertex
  std::vector<int> indices;      // three per triangle
  size_t triangle_count() const { return indices.size() / 3; }
};

// Binary or ASCII STL, scaled per axis. Throws wh::Error naming the file.
TriMesh read_stl(const std::string& path, const Vec3& scale = Vec3::Ones());

}  // namespace wh::robot
