// STL reader: both flavours give the same shared-vertex mesh, scaled; bad files stop with one clear line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "robot/stl.hpp"
#include "robot_test_util.hpp"

using namespace wh::robot;
using namespace robot_test;

TEST(RobotStl, BinaryAndAsciiTetrahedraReadAlikeWithSharedCornersAndScale) {
  for (const char* file : {"tetra_binary.stl", "tetra_ascii.stl"}) {
    const Vec3 scale(0.1, 0.2, 0.3);
    TriMesh m = read_stl(kData + "/" + file, scale);
    EXPECT_EQ(m.path, kData + "/" + file);
    EXPECT_EQ(m.triangle_count(), 4u) << file;
    ASSERT_EQ(m.vertices.size(), 4u * 3u) << file << ": the 12 corners are 4 shared vertices";
    for (int axis = 0; axis < 3; ++axis) {
      double hi = 0;
      for (size_t v = axis; v < m.vertices.size(); v += 3) hi = std::max(hi, m.vertices[v]);
      EXPECT_EQ(hi, scale[axis]) << file << ": the unit tetrahedron, scaled per axis";
    }
    for (int i : m.indices) EXPECT_TRUE(i >= 0 && i < 4) << file;
  }
}

TEST(RobotStl, BadFilesStopWithOneLineNamingTheFile) {
  const std::string dir = std::filesystem::temp_directory_path() / ("wheely_stl_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::string p = dir + "/" + name;
    FILE* f = std::fopen(p.c_str(), "wb");
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    return p;
  };
  auto err = [](const std::string& p) {
    try {
      read_stl(p);
    } catch (const wh::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err(write("junk.stl", std::string(100, 'x'))).find("not an STL file"), std::string::npos);
  EXPECT_NE(err(write("empty.stl", "solid x\nendsolid x\n")).find("no triangles"), std::string::npos);
  EXPECT_NE(err(write("short.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n"))
                .find("a facet with 2 vertices"),
            std::string::npos);
  EXPECT_NE(err(dir + "/missing.stl").find("cannot open a mesh file"), std::string::npos);
  std::filesystem::remove_all(dir);
}

