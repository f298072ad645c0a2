// The terrain as ODE geometry (lib/sim/ground): heightfields sit where the terrain says, z up, and the ground's
// lowest and highest points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <ode/ode.h>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "robot/model.hpp"
#include "sim/ode_pose.hpp"
#include "sim/world.hpp"
#include "world_test_util.hpp"

using namespace wh;
using namespace wh::sim;
using namespace world_test;

TEST(SimPhysics, HeightfieldSitsWhereTheTerrainSaysZUp) {
  terrain::Heightfield h;
  h.x0 = 1;
  h.y0 = -2;
  h.cell = 0.25;
  h.nx = 5;
  h.ny = 4;
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i) h.heights.push_back(static_cast<float>(0.1 * i + 0.03 * j * j));
  auto ground = Ground::make({}, {h}, std::nullopt);
  EXPECT_NEAR(ground->lowest(), 0.0, 1e-12);
  EXPECT_NEAR(ground->highest(), 0.4 + 0.27, 1e-6);
  dSpaceID space = dSimpleSpaceCreate(nullptr);
  ground->build(space);
  dGeomID ray = dCreateRay(nullptr, 10);
  for (int j = 0; j < h.ny; ++j) {
    for (int i = 0; i < h.nx; ++i) {
      const double x = h.x0 + i * h.cell, y = h.y0 + j * h.cell;
      // Nudge inside the grid so edge samples are hit from above.
      const double xi = std::clamp(x, h.x0 + 1e-6, h.x0 + (h.nx - 1) * h.cell - 1e-6);
      const double yi = std::clamp(y, h.y0 + 1e-6, h.y0 + (h.ny - 1) * h.cell - 1e-6);
      dGeomRaySet(ray, xi, yi, 5, 0, 0, -1);
      dContactGeom cg;
      const int n = dCollide(ray, dSpaceGetGeom(space, 0), 1, &cg, sizeof cg);
      ASSERT_EQ(n, 1) << i << "," << j;
      EXPECT_NEAR(cg.pos[2], h.heights[j * h.nx + i], 2e-5) << i << "," << j;
    }
  }
  dGeomDestroy(ray);
  dSpaceDestroy(space);
}

TEST(SimGround, PlanesBoxesAndTheSafetyFloor) {
  const auto plane = Ground::plane(0.25);
  EXPECT_EQ(plane->plane_z(), 0.25);
  EXPECT_EQ(plane->lowest(), 0.25);
  EXPECT_EQ(plane->highest(), 0.25);
  EXPECT_TRUE(plane->boxes().empty());
  EXPECT_EQ(plane->heightfield_count(), 0u);
  // A piece of two treads: lowest and highest are the treads' tops; the safety floor lies floor_depth below.
  terrain::Piece p;
  p.boxes = {{{0, 0, -0.5}, {1, 1, 1}}, {{1, 0, -0.4}, {1, 1, 1}}};
  const auto g = Ground::from_piece(p, 2.0);
  EXPECT_EQ(g->boxes().size(), 2u);
  EXPECT_DOUBLE_EQ(g->lowest(), 0.0);
  EXPECT_DOUBLE_EQ(g->highest(), 0.1);
  ASSERT_TRUE(g->plane_z().has_value());
  EXPECT_DOUBLE_EQ(*g->plane_z(), -2.0);
  EXPECT_FALSE(Ground::from_piece(p, 0)->plane_z().has_value());
  // Several pieces (a course) give one ground with all their geometry.
  terrain::Piece q;
  q.heightfield = ramp(0.1);
  const auto both = Ground::from_pieces({&p, &q}, 1.0);
  EXPECT_EQ(both->boxes().size(), 2u);
  EXPECT_EQ(both->heightfield_count(), 1u);
  EXPECT_NEAR(both->lowest(), -0.2, 1e-6);  // the ramp's low end, x = -2
  EXPECT_NEAR(*both->plane_z(), -1.2, 1e-6);
}

TEST(SimGround, MalformedHeightfieldsAreRefused) {
  terrain::Heightfield h = ramp(0);
  h.heights.pop_back();
  try {
    Ground::make({}, {h}, std::nullopt);
    ADD_FAILURE() << "a short heightfield was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "terrain: heightfield has 860 heights, expected nx * ny = 861");
  }
  h = ramp(0);
  h.nx = 1;
  EXPECT_THROW(Ground::make({}, {h}, std::nullopt), Error);
  h = ramp(0);
  h.cell = 0;
  EXPECT_THROW(Ground::make({}, {h}, std::nullopt), Error);
  h = ramp(0);
  h.heights[5] = std::nanf("");
  EXPECT_THROW(Ground::make({}, {h}, std::nullopt), Error);
}
