// The World (lib/sim/world): physical facts of the whole simulation (free fall, a passive pendulum's energy,
// Wheely standing, driving at wheel speed times radius, landing on a stair edge, the authors' URDF standing),
// and what world.cpp itself does: reset to a spawn, pushes, and the settings changed between steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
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

TEST(SimPhysics, FreeFallMatchesGravity) {
  SimConfig cfg;
  World w(load(kData + "/box.urdf"), cfg, Ground::plane(0), 1);
  Spawn s;
  s.height = 3.0;
  w.reset(s);
  const double g = cfg.gravity, h = cfg.dt;
  for (int n = 1; n <= 100; ++n) {
    w.physics_step();
    const dReal* p = dBodyGetPosition(w.body(0));
    const dReal* v = dBodyGetLinearVel(w.body(0));
    // Semi-implicit Euler: v_n = -g n h exactly, z_n = z_0 - g h^2 n (n + 1) / 2; within g h t / 2 of the exact fall.
    ASSERT_NEAR(v[2], -g * n * h, 1e-9) << n;
    ASSERT_NEAR(p[2], 3.0 - g * h * h * n * (n + 1) / 2.0, 1e-9) << n;
    const double t = n * h;
    ASSERT_NEAR(p[2], 3.0 - 0.5 * g * t * t, 0.5 * g * h * t + 1e-12) << n;
    EXPECT_DOUBLE_EQ(p[0], 0.0);
  }
}

// Energy of the pendulum above its lowest point at every turning point, and the worst deviation, over 10 s.
struct PendulumRun {
  std::vector<double> turning;
  double worst = 0;
};

PendulumRun swing_pendulum(double dt) {
  SimConfig cfg;
  cfg.dt = dt;
  cfg.wheel_kp = cfg.wheel_kd = 0;  // the pivot is continuous (velocity-controlled): zero gains make it passive
  World w(load(kData + "/pendulum.urdf"), cfg, Ground::plane(0), 1);
  EXPECT_TRUE(w.model().fixed_base());
  Spawn s;
  s.joint_pos = {M_PI / 3};
  w.reset(s);
  const double m = 1, g = cfg.gravity, L = 0.5, z_low = 2.0 - L;
  const double swing = m * g * L * (1 - std::cos(M_PI / 3));  // 2.45 J above the lowest point
  const double e0 = w.mechanical_energy() - m * g * z_low;
  EXPECT_NEAR(e0, swing, 1e-9);
  PendulumRun run;
  double prev = 0;
  const int n = static_cast<int>(std::lround(10.0 / dt));
  for (int i = 0; i < n; ++i) {
    w.physics_step();
    const double e = (w.mechanical_energy() - m * g * z_low) / e0;
    run.worst = std::max(run.worst, std::abs(e - 1));
    if (prev * w.joint_velocity(0) < 0) run.turning.push_back(e);
    prev = w.joint_velocity(0);
  }
  return run;
}

TEST(SimPhysics, PassivePendulumKeepsItsEnergy) {
  // At dt = 0.001 the energy stays within 1 % throughout.
  PendulumRun fine = swing_pendulum(0.001);
  EXPECT_LT(fine.worst, 0.01);
  // At the default dt = 0.005: first-order (symplectic) Euler swings the energy by about +-1 % within a period,
  // and the hinge's error correction (ERP 0.2) drains about 0.13 % a second; it never gains energy.
  PendulumRun run = swing_pendulum(0.005);
  ASSERT_GE(run.turning.size(), 12u) << "13 half-swings in 10 s";
  EXPECT_LT(run.worst, 0.03);
  for (size_t i = 1; i < run.turning.size(); ++i) EXPECT_LE(run.turning[i], run.turning[i - 1] + 1e-4) << i;
  EXPECT_GT(run.turning.back(), 0.985) << "loses under 1.5 % in 10 s";
  EXPECT_LE(run.turning.front(), 1.0 + 1e-3);
}

TEST(SimWheely, StandsStillFor10Seconds) {
  SimConfig cfg;
  auto w = landed(cfg);
  const State start = w->state();
  double zmin = 1e9, zmax = -1e9;
  for (int i = 0; i < 500; ++i) {  // 10 s at 50 Hz
    w->step();
    ASSERT_FALSE(w->blown_up());
    zmin = std::min(zmin, w->state().base_pos[2]);
    zmax = std::max(zmax, w->state().base_pos[2]);
  }
  const State& s = w->state();
  EXPECT_LT(zmax - zmin, 0.01) << "base height steady within 1 cm";
  EXPECT_LT(std::hypot(s.base_pos[0] - start.base_pos[0], s.base_pos[1] - start.base_pos[1]), 0.01) << "drift";
  EXPECT_GT(zmin, 0.12) << "standing on its wheels, not on its belly";
  EXPECT_EQ(s.self_contacts, 0);
  // Only the wheels touch; the ground carries the weight exactly (the legs' sideways pushes cancel out).
  const robot::Model& m = w->model();
  const double weight = m.total_mass() * cfg.gravity;
  double load = 0;
  for (size_t b = 0; b < m.bodies.size(); ++b) {
    const bool wheel = m.bodies[b].name.find("wheel") != std::string::npos;
    EXPECT_EQ(s.body_contact[b] != 0, wheel) << m.bodies[b].name;
    load += wheel ? s.contact_force[b] : 0.0;
  }
  EXPECT_NEAR(s.ground_force[2], weight, 1e-3 * weight);
  EXPECT_LT(std::hypot(s.ground_force[0], s.ground_force[1]), 1e-3 * weight);
  EXPECT_GE(load, weight * (1 - 1e-3));
  EXPECT_NEAR(s.projected_gravity[2], -1.0, 1e-3);
  EXPECT_NEAR(s.imu_lin_acc[2], cfg.gravity, 0.05);
  EXPECT_LT(std::abs(s.imu_ang_vel[0]) + std::abs(s.imu_ang_vel[1]) + std::abs(s.imu_ang_vel[2]), 1e-2);
  for (size_t k = 0; k < 12; ++k) EXPECT_NEAR(s.joint_pos[k], w->joint_map().default_pos[k], 0.05) << k;
}

TEST(SimWheely, DrivesAtWheelSpeedTimesRadius) {
  for (double friction : {0.25, 1.0, 1.25}) {
    for (double wheel : {5.0, 10.0, 20.0}) {
      SimConfig cfg;
      cfg.friction = friction;
      auto w = landed(cfg);
      auto a = drive_action(cfg, wheel);
      w->set_action(a.data());
      for (int i = 0; i < 75; ++i) w->step();  // 1.5 s to reach speed
      const State s0 = w->state();
      for (int i = 0; i < 100; ++i) w->step();  // 2 s
      const State& s1 = w->state();
      ASSERT_FALSE(w->blown_up());
      const double v = (s1.base_pos[0] - s0.base_pos[0]) / (s1.t - s0.t);
      EXPECT_NEAR(v, wheel * 0.05, 0.05 * wheel * 0.05) << "mu " << friction << " w " << wheel;
      EXPECT_LT(std::abs(s1.base_pos[1] - s0.base_pos[1]), 0.02 * std::abs(v) * 2) << "straight";
      EXPECT_GT(s1.power, 0.0);
    }
  }
}

TEST(SimWheely, DroppedOntoAStairEdgeDoesNotExplode) {
  // Two treads, 0.10 m apart in height, edge at x = 0 under the robot's middle.
  std::vector<terrain::Box> boxes = {{{-1.0, 0, -0.5}, {2.0, 2.0, 1.0}}, {{1.0, 0, -0.4}, {2.0, 2.0, 1.0}}};
  for (double heading : {0.0, 0.3, M_PI / 2}) {
    SimConfig cfg;
    World w(wheely(), cfg, Ground::make(boxes, {}, std::nullopt), 5);
    Spawn s;
    s.ground = {0.0, 0.0, 0.1};
    s.heading = heading;
    w.reset(s);
    std::vector<double> a(16, 0.0);
    w.set_action(a.data());
    double vmax = 0;
    for (int i = 0; i < 150; ++i) {
      w.step();
      ASSERT_FALSE(w.blown_up()) << "heading " << heading << " step " << i;
      const auto& v = w.state().base_lin_vel;
      vmax = std::max(vmax, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    }
    EXPECT_LT(vmax, 4.0) << "no body flung away (a 0.375 m drop lands at about 2.3 m/s)";
    EXPECT_LT(std::abs(w.state().base_lin_vel[2]), 0.2) << "it comes to rest";
  }
}

TEST(SimWheely, AuthorsUrdfStands) {
  if (!std::filesystem::exists(kAuthors)) GTEST_SKIP() << "authors' URDF not found at " << kAuthors;
  SimConfig cfg;
  World w(load(kAuthors), cfg, Ground::plane(0), 3);
  ASSERT_TRUE(w.joint_map().wheely);
  std::vector<double> a(16, 0.0);
  w.set_action(a.data());
  for (int i = 0; i < 50; ++i) w.step();
  const double z1 = w.state().base_pos[2];
  double zmin = z1, zmax = z1;
  for (int i = 0; i < 150; ++i) {
    w.step();
    ASSERT_FALSE(w.blown_up());
    zmin = std::min(zmin, w.state().base_pos[2]);
    zmax = std::max(zmax, w.state().base_pos[2]);
  }
  EXPECT_LT(zmax - zmin, 0.01);
  // Standing on its four wheels only, which carry the whole weight (within 2 %: its mesh wheels are polygonal
  // prisms and rock a little on their facets).
  const double weight = w.model().total_mass() * cfg.gravity;
  EXPECT_NEAR(w.state().ground_force[2], weight, 0.02 * weight);
  for (size_t b = 0; b < w.model().bodies.size(); ++b)
    EXPECT_EQ(w.state().body_contact[b] != 0, w.model().bodies[b].name.back() == 'W') << w.model().bodies[b].name;
}

TEST(SimWorld, ResetPlacesTheBaseOverTheSpawnPointAndRefusesNonFiniteSpawns) {
  SimConfig cfg;
  World w(wheely(), cfg, Ground::plane(0.5), 1);
  Spawn s;
  s.ground = {1.0, -2.0, 0.5};
  w.reset(s);
  EXPECT_NEAR(w.state().base_pos[0], 1.0, 1e-12);
  EXPECT_NEAR(w.state().base_pos[1], -2.0, 1e-12);
  EXPECT_NEAR(w.state().base_pos[2], 0.5 + cfg.spawn_height, 1e-12);
  EXPECT_EQ(w.state().step, 0);
  EXPECT_EQ(w.state().t, 0.0);
  s.heading = 0.3;  // yaw about z: the base quaternion (cos 0.15, 0, 0, sin 0.15)
  w.reset(s);
  EXPECT_NEAR(w.state().base_quat[0], std::cos(0.15), 1e-9);
  EXPECT_NEAR(w.state().base_quat[1], 0.0, 1e-9);
  EXPECT_NEAR(w.state().base_quat[2], 0.0, 1e-9);
  EXPECT_NEAR(w.state().base_quat[3], std::sin(0.15), 1e-9);
  s.height = 0.6;
  w.reset(s);
  EXPECT_NEAR(w.state().base_pos[2], 1.1, 1e-12);
  Spawn bad = s;
  bad.ground[0] = NAN;
  EXPECT_THROW(w.reset(bad), UsageError);
  bad = s;
  bad.heading = INFINITY;
  EXPECT_THROW(w.reset(bad), UsageError);
}

TEST(SimWorld, APushSetsTheBasesHorizontalVelocityAndCarriesEveryLink) {
  SimConfig cfg;
  auto w = landed(cfg, 0.3);
  std::vector<std::array<double, 3>> before;
  for (size_t i = 0; i < w->model().bodies.size(); ++i) {
    if (!w->body(i)) {
      before.push_back({0, 0, 0});
      continue;
    }
    const dReal* v = dBodyGetLinearVel(w->body(i));
    before.push_back({v[0], v[1], v[2]});
  }
  const auto base = w->state().base_lin_vel;
  w->push_base(0.5, -0.2);
  for (size_t i = 0; i < before.size(); ++i) {
    if (!w->body(i)) continue;
    const dReal* v = dBodyGetLinearVel(w->body(i));
    EXPECT_NEAR(v[0] - before[i][0], 0.5 - base[0], 1e-12) << i;
    EXPECT_NEAR(v[1] - before[i][1], -0.2 - base[1], 1e-12) << i;
    EXPECT_EQ(v[2], before[i][2]) << i;
  }
  EXPECT_THROW(w->push_base(NAN, 0), UsageError);
}

TEST(SimWorld, SettingsBetweenStepsAreChecked) {
  World w(wheely(), SimConfig{}, Ground::plane(0), 1);
  w.set_friction(0.4);
  EXPECT_EQ(w.friction(), 0.4);
  try {
    w.set_friction(-1);
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "friction must be a finite number >= 0");
  }
  EXPECT_EQ(w.friction(), 0.4);
  try {
    w.set_ground(nullptr);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "simulator: no ground");
  }
  w.set_ground(Ground::plane(0.2));
  EXPECT_EQ(w.ground().plane_z(), 0.2);
}

TEST(SimWorld, APushChangesTheRobotsMomentumByItsMassTimesTheBasesVelocityChange) {
  SimConfig cfg;
  auto w = landed(cfg, 0.3);
  auto momentum = [&] {
    std::array<double, 3> p{};
    for (size_t i = 0; i < w->model().bodies.size(); ++i) {
      if (!w->body(i)) continue;
      const dReal* v = dBodyGetLinearVel(w->body(i));
      for (int a = 0; a < 3; ++a) p[a] += w->model().bodies[i].mass * v[a];
    }
    return p;
  };
  double mass = 0;
  for (const robot::Body& b : w->model().bodies) mass += b.mass;
  const auto before = momentum();
  const auto base = w->state().base_lin_vel;
  w->push_base(0.8, 0.3);  // legged_gym's push: the base's horizontal velocity set, every link carried with it
  const auto after = momentum();
  EXPECT_NEAR(after[0] - before[0], mass * (0.8 - base[0]), 1e-9);
  EXPECT_NEAR(after[1] - before[1], mass * (0.3 - base[1]), 1e-9);
  EXPECT_EQ(after[2], before[2]);
}
