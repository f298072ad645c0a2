// Our LCP driver (lib/sim/ode_lcp) against libode's Dantzig driver on Wheely's own steps, and the wheel-on-face
// collider (lib/sim/wheel_contact) against ODE's cylinder-box collider; and worlds stepping in their thread's
// working memory (lib/sim/ode_runtime) as in their own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <ode/ode.h>

#include "core/rng.hpp"
#include "robot/model.hpp"
#include "robot/urdf.hpp"
#include "sim/ode_lcp.hpp"
#include "sim/ode_runtime.hpp"
#include "sim/wheel_contact.hpp"
#include "sim/world.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::sim;

namespace {

// Every body's position and velocity after the last step, flattened.
std::vector<double> bodies(const World& w) {
  std::vector<double> v;
  for (size_t b = 0; b < w.model().bodies.size(); ++b) {
    dBodyID id = w.body(b);
    if (!id) continue;
    for (const dReal* p : {dBodyGetPosition(id), dBodyGetLinearVel(id), dBodyGetAngularVel(id)})
      for (int k = 0; k < 3; ++k) v.push_back(p[k]);
  }
  return v;
}

// Flat ground as one box (a grid tile) or stairs as boxes: the geometry the training terrains use.
std::shared_ptr<const Ground> boxes(bool stairs) {
  std::vector<terrain::Box> b;
  if (!stairs) {
    b.push_back({{0, 0, -0.5}, {20, 20, 1}});
  } else {
    b.push_back({{-1.5, 0, -0.5}, {3, 20, 1}});
    for (int i = 0; i < 6; ++i) b.push_back({{0.5 + i, 0, -0.5 + 0.06 * (i + 1)}, {1, 20, 1}});
  }
  return Ground::make(b, {}, std::nullopt);
}

// World::add_contacts' merge: contacts closer than 1 cm are one, the deepest kept.
int merge(dContactGeom* c, int n) {
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    int same = -1;
    for (int k = 0; k < kept; ++k)
      if (std::hypot(c[i].pos[0] - c[k].pos[0], c[i].pos[1] - c[k].pos[1], c[i].pos[2] - c[k].pos[2]) < 0.01) same = k;
    if (same < 0) c[kept++] = c[i];
    else if (c[i].depth > c[same].depth) c[same] = c[i];
  }
  return kept;
}

}  // namespace

// From the same state, one control step (4 physics steps) with our driver and with libode's, under random leg
// and wheel targets that keep motors at their effort bounds and wheels landing, rolling and slipping: the same
// bodies' motion to well under a micrometre and a micrometre per second, and the same joint torques.
TEST(OdeLcp, StepsLikeLibodesDantzigDriver) {
  ode::ensure_initialized();
  ASSERT_TRUE(ode::original_lcp_found());
  for (bool stairs : {false, true}) {
    SimConfig ours_cfg, theirs_cfg;
    theirs_cfg.sparse_lcp = false;
    auto ground = boxes(stairs);
    World ours(wh::test::wheely(), ours_cfg, ground, 3), theirs(wh::test::wheely(), theirs_cfg, ground, 3);
    Spawn spawn;
    spawn.ground = {stairs ? -0.6 : 0.0, 0, 0};
    ours.reset(spawn);
    Rng rng(stairs ? 11 : 12);
    std::vector<double> a(ours.action_size());
    const ode::LcpStats before = ode::lcp_stats();
    double worst_pos = 0, worst_vel = 0, worst_tau = 0, max_tau = 0;
    for (int step = 0; step < 150; ++step) {
      for (size_t k = 0; k < a.size(); ++k) a[k] = (k >= 12 ? 8.0 : 2.0) * (rng.uniform() - 0.5) + (k >= 12 ? 4.0 : 0.0);
      auto state = test::unpack(ours.save_state());
      theirs.load_state(io::Fields(state.get(), "state"));
      ours.set_action(a.data());
      theirs.set_action(a.data());
      ours.step();
      theirs.step();
      ASSERT_FALSE(ours.blown_up());
      ASSERT_FALSE(theirs.blown_up());
      const std::vector<double> x = bodies(ours), y = bodies(theirs);
      for (size_t i = 0; i < x.size(); ++i) {
        const bool position = (i / 3) % 3 == 0;
        (position ? worst_pos : worst_vel) = std::max(position ? worst_pos : worst_vel, std::abs(x[i] - y[i]));
      }
      for (size_t k = 0; k < ours.state().joint_torque.size(); ++k) {
        worst_tau = std::max(worst_tau, std::abs(ours.state().joint_torque[k] - theirs.state().joint_torque[k]));
        max_tau = std::max(max_tau, std::abs(theirs.state().joint_torque[k]));
      }
    }
    const ode::LcpStats after = ode::lcp_stats();
    EXPECT_LT(worst_pos, 1e-7) << (stairs ? "stairs" : "flat") << ": positions, m";
    EXPECT_LT(worst_vel, 1e-5) << (stairs ? "stairs" : "flat") << ": velocities, m/s or rad/s";
    EXPECT_LT(worst_tau, 1e-4 * max_tau) << (stairs ? "stairs" : "flat") << ": joint torques";
    EXPECT_GT(max_tau, 0.5) << "the motors worked";
    EXPECT_GE(after.calls - before.calls, 150u * 4u) << "our driver solved every physics step";
    EXPECT_EQ(after.fallbacks, before.fallbacks);
    EXPECT_GT(after.bounded - before.bounded, 0u) << "contacts and motors at their bounds went to the sub-problem";
  }
}

// A leg whose hip and thigh are 30 m boxes (inside the URDF's 100 m bound), held on the plane: they touch the
// ground and the other links at hundreds of rows, so our driver hands libode's a sub-problem of some 270 rows, in
// more than one round a step. Each call took its scratch from the step's arena anew, which dWorldStep sizes for one
// call, and libode aborted on its arena assertion (exit 134) in the first step; each call now finds the room the
// step left, and ours solves every step itself (the robot is thrown in its third step, as under libode's driver).
TEST(OdeLcp, HugeBoxesOnALegSolveInTheRoomTheStepLeft) {
  ode::ensure_initialized();
  std::string urdf = wh::test::read_file(std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf");
  for (const char* box : {"<box size=\"0.13 0.035 0.03\"", "<box size=\"0.14 0.02 0.03\""}) {
    const size_t at = urdf.find(box);
    ASSERT_NE(at, std::string::npos) << box;
    urdf.replace(at, std::string(box).size(), "<box size=\"30 30 30\"");
  }
  auto model = std::make_shared<const robot::Model>(robot::parse_urdf(urdf, ".", "huge-leg.urdf"));
  SimConfig cfg;
  World w(model, cfg, Ground::plane(0), 3);
  w.reset(Spawn{});
  std::vector<double> hold(w.action_size(), 0.0);
  const ode::LcpStats before = ode::lcp_stats();
  for (int step = 0; step < 2; ++step) {
    w.set_action(hold.data());
    w.step();
    ASSERT_FALSE(w.blown_up()) << "step " << step;
  }
  const ode::LcpStats after = ode::lcp_stats();
  const uint64_t calls = after.calls - before.calls, resolves = after.resolves - before.resolves;
  EXPECT_EQ(after.fallbacks, before.fallbacks) << "our driver solved every LCP itself";
  EXPECT_EQ(calls, 2u * static_cast<uint64_t>(cfg.decimation)) << "every physics step";
  EXPECT_GT(resolves, 0u) << "steps that called libode's driver more than once";
  EXPECT_GT((after.bounded - before.bounded) / (calls + resolves), 200u) << "rows in each sub-problem";
}

// Determinism: the driver keeps per-world history (which motors were at their bounds), so a checkpoint must carry
// it: a world restored mid-run steps exactly as the original.
TEST(OdeLcp, RestoredWorldStepsBitForBit) {
  ode::ensure_initialized();
  SimConfig cfg;
  auto ground = boxes(false);
  World a(wh::test::wheely(), cfg, ground, 5), b(wh::test::wheely(), cfg, ground, 5);
  a.reset(Spawn{});
  Rng rng(21);
  std::vector<double> act(a.action_size());
  auto random_action = [&] {
    for (size_t k = 0; k < act.size(); ++k) act[k] = (k >= 12 ? 8.0 : 2.0) * (rng.uniform() - 0.5);
  };
  for (int i = 0; i < 60; ++i) {
    random_action();
    a.set_action(act.data());
    a.step();
  }
  auto state = test::unpack(a.save_state());
  b.load_state(io::Fields(state.get(), "state"));
  for (int i = 0; i < 60; ++i) {
    random_action();
    a.set_action(act.data());
    b.set_action(act.data());
    a.step();
    b.step();
    ASSERT_EQ(bodies(a), bodies(b)) << "step " << i;
  }
}

// Three worlds, on flat boxes and stairs, stepped in turn under random saturating actions: lent the thread's one
// working memory (the default) they move bit for bit as each in its own (ODE's default), step after step.
TEST(OdeRuntime, WorldsSharingTheThreadsMemoryStepAsInTheirOwn) {
  ode::ensure_initialized();
  SimConfig cfg;
  auto run = [&](bool shared) {
    ode::set_shared_memory(shared);
    std::vector<std::unique_ptr<World>> worlds;
    for (int i = 0; i < 3; ++i) {
      worlds.push_back(std::make_unique<World>(wh::test::wheely(), cfg, boxes(i == 1), 11 + i));
      worlds.back()->reset(Spawn{});
    }
    Rng rng(8);
    std::vector<double> act(worlds[0]->action_size()), trace;
    for (int step = 0; step < 50; ++step)
      for (auto& w : worlds) {
        for (size_t k = 0; k < act.size(); ++k) act[k] = (k >= 12 ? 8.0 : 2.0) * (rng.uniform() - 0.5);
        w->set_action(act.data());
        w->step();
        const auto b = bodies(*w);
        trace.insert(trace.end(), b.begin(), b.end());
      }
    ode::set_shared_memory(true);
    return trace;
  };
  const auto own = run(false), shared = run(true);
  ASSERT_EQ(own.size(), shared.size());
  EXPECT_GT(own.size(), 3u * 50u * 9u);
  for (size_t i = 0; i < own.size(); ++i) ASSERT_EQ(own[i], shared[i]) << "value " << i;
}

// Random wheel poses over a box, away from its edges: the same contacts as ODE's cylinder-box collider, once both
// are merged as the world merges them (points closer than 1 cm); and -1 near an edge or when the wheel stands on
// an end.
TEST(WheelContact, MatchesOdesCylinderBoxOnTheTopFace) {
  ode::ensure_initialized();
  dSpaceID space = dSimpleSpaceCreate(nullptr);
  dGeomID box = dCreateBox(space, 4, 3, 1);
  dGeomSetPosition(box, 0.5, -0.2, 0.3);  // top face at z = 0.8
  const double radius = 0.05, length = 0.015;
  dGeomID cyl = dCreateCylinder(space, radius, length);
  Rng rng(4);
  int compared = 0, touching = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    // An axle roughly horizontal (as a wheel's), tilted up to 25 degrees, at a height from floating to sunk 8 mm.
    const double yaw = 2 * M_PI * rng.uniform(), tilt = (rng.uniform() - 0.5) * 0.87;
    const double x = -1.2 + 3.4 * rng.uniform(), y = -1.5 + 2.6 * rng.uniform();
    const double z = 0.8 + radius * std::cos(tilt) - 0.008 + 0.02 * rng.uniform();
    dMatrix3 R;
    // Axis (local z) = (cos yaw cos tilt, sin yaw cos tilt, sin tilt); the rest any right-handed frame.
    const double ax[3] = {std::cos(yaw) * std::cos(tilt), std::sin(yaw) * std::cos(tilt), std::sin(tilt)};
    dRFromZAxis(R, ax[0], ax[1], ax[2]);
    dGeomSetRotation(cyl, R);
    dGeomSetPosition(cyl, x, y, z);
    dContactGeom ours[8], theirs[8];
    const int n = collide_cylinder_box_top(cyl, box, 4, ours);
    if (n < 0) continue;
    ++compared;
    int m = dCollide(cyl, box, 4, theirs, sizeof(dContactGeom));
    // As the world uses them: points of one pair closer than 1 cm merged, the deepest kept.
    const int mine = merge(ours, n);
    const int kept = merge(theirs, m);
    ASSERT_EQ(mine, kept) << "trial " << trial << " tilt " << tilt << " z " << z;
    touching += mine > 0;
    for (int i = 0; i < mine; ++i) {
      EXPECT_NEAR(ours[i].normal[2], 1.0, 1e-12);
      // Match each of ours with the nearest of theirs (orders may differ).
      double best = 1e9;
      int j = -1;
      for (int k = 0; k < kept; ++k) {
        const double d = std::hypot(ours[i].pos[0] - theirs[k].pos[0], ours[i].pos[1] - theirs[k].pos[1]);
        if (d < best) best = d, j = k;
      }
      ASSERT_GE(j, 0);
      EXPECT_LT(best, 1e-6) << "trial " << trial << ": contact position, m";
      EXPECT_NEAR(ours[i].depth, theirs[j].depth, 1e-6) << "trial " << trial;
      EXPECT_NEAR(theirs[j].normal[2], 1.0, 1e-9) << "ODE's normal is the face's too";
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(touching, 500);
  // Near an edge, or standing on an end: not this case.
  dGeomSetPosition(cyl, 2.48, 0, 0.84);
  dContactGeom c[8];
  EXPECT_EQ(collide_cylinder_box_top(cyl, box, 4, c), -1) << "within reach of the box's side";
  dMatrix3 up;
  dRSetIdentity(up);
  dGeomSetRotation(cyl, up);
  dGeomSetPosition(cyl, 0, 0, 0.8 + 0.5 * length - 0.001);
  EXPECT_EQ(collide_cylinder_box_top(cyl, box, 4, c), -1) << "standing on an end";
  dSpaceDestroy(space);
}
