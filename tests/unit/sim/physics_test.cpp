// Physics validation: each test asserts a physical fact (free fall, energy, Coulomb friction, standing, rolling).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <ode/ode.h>

#include "core/rng.hpp"
#include "robot/model.hpp"
#include "sim/ode_pose.hpp"
#include "sim/world.hpp"

using namespace wh;
using namespace wh::sim;

namespace {

const std::string kData = WHEELY_TEST_DATA;
const std::string kOurs = std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf";
const std::string kAuthors = std::string(WHEELY_SOURCE_DIR) + "/../shared/reference/wheely-authors/URDFs/V2-9.urdf";

std::shared_ptr<const robot::Model> load(const std::string& path) {
  return std::make_shared<const robot::Model>(robot::load_urdf(path));
}

std::shared_ptr<const robot::Model> wheely() {
  static std::shared_ptr<const robot::Model> m = load(kOurs);
  return m;
}

// A ramp rising along +x at angle theta through the origin, as a heightfield.
terrain::Heightfield ramp(double tan_theta) {
  terrain::Heightfield h;
  h.x0 = -2;
  h.y0 = -1;
  h.cell = 0.1;
  h.nx = 41;
  h.ny = 21;
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i) h.heights.push_back(static_cast<float>((h.x0 + i * h.cell) * tan_theta));
  return h;
}

// Place a free body's link frame at p with rotation R, at rest.
void place(World& w, size_t body, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  robot::Transform link = robot::Transform::Identity();
  link.linear() = R;
  link.translation() = p;
  set_body_pose(w.body(body), link, w.model().bodies[body].com);
}

// Land Wheely on a flat plane and let it settle for `settle` seconds of default-pose control.
std::unique_ptr<World> landed(const SimConfig& cfg, double settle = 1.0) {
  auto w = std::make_unique<World>(wheely(), cfg, Ground::plane(0), 7);
  std::vector<double> a(w->action_size(), 0.0);
  w->set_action(a.data());
  const int n = static_cast<int>(std::lround(settle / cfg.control_dt()));
  for (int i = 0; i < n; ++i) w->step();
  return w;
}

std::vector<double> drive_action(const SimConfig& cfg, double wheel_speed) {
  std::vector<double> a(16, 0.0);
  for (int k = 12; k < 16; ++k) a[k] = wheel_speed / cfg.wheel_action_scale;
  return a;
}

}  // namespace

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

TEST(SimPhysics, BoxOnAnInclineSlidesExactlyWhenTanAngleExceedsFriction) {
  for (double tan_theta : {0.40, 0.48, 0.52, 0.60}) {
    SimConfig cfg;
    cfg.friction = 0.5;
    auto ground = Ground::make({}, {ramp(tan_theta)}, std::nullopt);
    World w(load(kData + "/box.urdf"), cfg, ground, 1);
    const double th = std::atan(tan_theta);
    Eigen::Matrix3d R = Eigen::AngleAxisd(-th, Eigen::Vector3d::UnitY()).toRotationMatrix();
    Eigen::Vector3d n = R * Eigen::Vector3d::UnitZ();
    place(w, 0, n * 0.0505, R);
    double s_half = 0, v_half = 0, v_end = 0, s_end = 0;
    for (int i = 1; i <= 400; ++i) {  // 2 s
      w.physics_step();
      const dReal* p = dBodyGetPosition(w.body(0));
      const dReal* v = dBodyGetLinearVel(w.body(0));
      const double along = -(p[0] * std::cos(th) + p[2] * std::sin(th));  // distance down the slope
      const double speed = -(v[0] * std::cos(th) + v[2] * std::sin(th));
      if (i == 200) s_half = along, v_half = speed;
      if (i == 400) s_end = along, v_end = speed;
    }
    const double g = cfg.gravity;
    if (tan_theta < cfg.friction) {
      EXPECT_LT(std::abs(s_end), 1e-3) << "tan " << tan_theta << ": sticks";
    } else {
      const double a = g * (std::sin(th) - cfg.friction * std::cos(th));
      EXPECT_NEAR((v_end - v_half) / 1.0, a, 0.05 * a) << "tan " << tan_theta << ": slides at g (sin - mu cos)";
      EXPECT_NEAR(s_end - s_half, v_half + 0.5 * a, 0.05 * (v_half + 0.5 * a)) << "tan " << tan_theta;
    }
  }
}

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

// A chain of 0.1 m cubes hinged to the world 0.06 m apart, so each overlaps the next and the one after.
std::shared_ptr<const robot::Model> cube_chain(int links) {
  std::string xml = "<robot name='chain'><link name='world'/>";
  const std::string inertial =
      "<inertial><mass value='1'/><inertia ixx='0.00167' ixy='0' ixz='0' iyy='0.00167' iyz='0' izz='0.00167'/></inertial>"
      "<collision><geometry><box size='0.1 0.1 0.1'/></geometry></collision>";
  std::string parent = "world";
  for (int i = 0; i < links; ++i) {
    const std::string name = "l" + std::to_string(i);
    xml += "<link name='" + name + "'>" + inertial + "</link><joint name='j" + std::to_string(i) +
           "' type='continuous'><parent link='" + parent + "'/><child link='" + name + "'/><origin xyz='" +
           (i == 0 ? "0 0 1" : "0.03 0 0") + "'/><axis xyz='0 0 1'/></joint>";
    parent = name;
  }
  return std::make_shared<const robot::Model>(robot::parse_urdf(xml + "</robot>", kData, "chain.urdf"));
}

int self_contacts(const std::shared_ptr<const robot::Model>& m, bool self) {
  SimConfig cfg;
  cfg.gravity = 0;
  cfg.self_collision = self;
  cfg.wheel_kp = cfg.wheel_kd = 0;  // passive hinges
  World w(m, cfg, Ground::plane(-10), 1);
  w.physics_step();
  w.sense();
  EXPECT_EQ(w.state().contacts, 0);
  return w.state().self_contacts;
}

TEST(SimPhysics, AdjacentLinksNeverCollideOthersOnlyWithSelfCollision) {
  // Two overlapping links that share a joint: never.
  EXPECT_EQ(self_contacts(cube_chain(2), true), 0);
  // The first and third overlap too and share no joint: they collide, unless self-collision is off.
  EXPECT_GT(self_contacts(cube_chain(3), true), 0);
  EXPECT_EQ(self_contacts(cube_chain(3), false), 0);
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

// The joint rate as the motor row sees it: the relative angular velocity of the two bodies about the axis
// the joint had at the start of the step (ODE's reported rate uses the end-of-step axis, a second-order difference).
double rate_about(dJointID j, const dVector3 axis) {
  dBodyID c = dJointGetBody(j, 0), p = dJointGetBody(j, 1);
  const dReal* wc = dBodyGetAngularVel(c);
  dVector3 wp = {0, 0, 0, 0};
  if (p) {
    const dReal* w = dBodyGetAngularVel(p);
    for (int i = 0; i < 3; ++i) wp[i] = w[i];
  }
  return axis[0] * (wc[0] - wp[0]) + axis[1] * (wc[1] - wp[1]) + axis[2] * (wc[2] - wp[2]);
}

TEST(SimWheely, TorqueReadBackIsTheClippedImplicitPd) {
  SimConfig cfg;
  auto w = landed(cfg, 0.5);
  Rng rng(3);
  std::vector<double> a(16);
  const double h = cfg.dt;
  int unclipped = 0, clipped = 0;
  for (int c = 0; c < 40; ++c) {
    for (double& x : a) x = rng.uniform(-4, 4);
    w->set_action(a.data());
    for (int s = 0; s < cfg.decimation; ++s) {
      std::vector<double> q0(16), qd0(16);
      std::vector<std::array<dReal, 4>> axis(16);
      for (size_t k = 0; k < 16; ++k) {
        q0[k] = w->joint_position(k);
        qd0[k] = w->joint_velocity(k);
        dJointGetHingeAxis(w->ode_joint(k), axis[k].data());
      }
      w->physics_step();
      ASSERT_FALSE(w->blown_up());
      for (size_t k = 0; k < 16; ++k) {
        const robot::Joint& j = w->model().joints[w->joint_map().model_joint[k]];
        const double tau = w->applied_torque(k);
        const double qd = rate_about(w->ode_joint(k), axis[k].data());
        const double target = k < 12 ? w->joint_map().default_pos[k] + cfg.leg_action_scale * a[k]
                                     : cfg.wheel_action_scale * a[k];
        const double pd = k < 12 ? cfg.leg_kp * (target - q0[k] - h * qd) - cfg.leg_kd * qd
                                 : cfg.wheel_kp * (target - qd) - cfg.wheel_kd * (qd - qd0[k]) / h;
        ASSERT_LE(std::abs(tau), j.effort * (1 + 1e-9)) << j.name;
        if (w->speed_held(k)) continue;  // at its rated speed the motor holds that speed instead of the PD
        if (std::abs(pd) < j.effort * 0.999) {
          EXPECT_NEAR(tau, pd, 1e-6 * j.effort) << j.name << ": unclipped torque is the implicit PD";
          ++unclipped;
        } else if (std::abs(tau) > j.effort * 0.999) {
          EXPECT_GT(tau * pd, 0) << j.name << ": clipped on the PD's side";
          ++clipped;
        }
      }
    }
  }
  EXPECT_GT(unclipped, 1000);
  EXPECT_GT(clipped, 10);
}

TEST(SimWheely, MotorsNeverDriveJointsPastTheirRatedSpeed) {
  SimConfig cfg;
  cfg.gravity = 0;  // floating, so nothing but the motors moves the legs
  World w(wheely(), cfg, Ground::plane(-10), 1);
  std::vector<double> a(16, 0.0);
  double fastest_leg = 0, fastest_wheel = 0;
  for (int i = 0; i < 100; ++i) {
    for (size_t k = 0; k < 16; ++k) a[k] = (i / 10) % 2 ? 100.0 : -100.0;  // saturate, reversing every 0.2 s
    w.set_action(a.data());
    for (int s = 0; s < cfg.decimation; ++s) {
      w.physics_step();
      for (size_t k = 0; k < 12; ++k) fastest_leg = std::max(fastest_leg, std::abs(w.joint_velocity(k)));
      for (size_t k = 12; k < 16; ++k) fastest_wheel = std::max(fastest_wheel, std::abs(w.joint_velocity(k)));
    }
  }
  EXPECT_GT(fastest_leg, 7.5);
  EXPECT_LT(fastest_leg, 8.06 * 1.1) << "leg joints: rated 8.06 rad/s";
  EXPECT_GT(fastest_wheel, 20.0);
  EXPECT_LE(fastest_wheel, 25.0 * 1.01) << "wheels reach their target, 0.25 x 100 rad/s";
}

// A joint held at its rated speed reads a hair under it (ODE reports the rate about the end-of-step axis), so
// without a tolerance it drops out of holding and is caught again a step later at the cost of a second physics
// step. With it: under random saturating leg targets no motor ever drives its joint past the rated speed, and the
// world re-steps far less often.
TEST(SimWheely, HeldJointsStayHeldWithoutSecondSteps) {
  uint64_t resteps[2] = {0, 0};
  for (int variant = 0; variant < 2; ++variant) {
    SimConfig cfg;
    cfg.held_read_tolerance = variant == 0 ? 0.0 : 1e-3;
    World w(wheely(), cfg, Ground::plane(0), 2);
    w.reset(Spawn{});
    Rng rng(9);
    std::vector<double> act(16);
    w.clear_timing();
    double worst = 0;
    for (int i = 0; i < 150; ++i) {
      for (size_t k = 0; k < 16; ++k) act[k] = (k < 12 ? 6.0 : 60.0) * (rng.uniform() - 0.5);
      w.set_action(act.data());
      w.step();
      ASSERT_FALSE(w.blown_up());
      for (size_t k = 0; k < 12; ++k)
        if (w.state().joint_torque[k] * w.state().joint_vel[k] > 0) worst = std::max(worst, std::abs(w.state().joint_vel[k]));
    }
    if (variant == 1) EXPECT_LT(worst, 8.06 * (1 + 1e-3)) << "a motor drove its joint past its rated speed";
    resteps[variant] = w.timing().resteps;
  }
  EXPECT_GT(resteps[0], 0u);
  EXPECT_LT(resteps[1], resteps[0] * 3 / 4) << "held joints kept dropping out";
}

TEST(SimWheely, EnergyIsTheIntegralOfPower) {
  SimConfig cfg;
  auto w = landed(cfg, 0.5);
  const double e0 = w->state().energy;
  auto a = drive_action(cfg, 10);
  a[1] = 1.0;  // and bend a hip, so legs work too
  w->set_action(a.data());
  double integral = 0;
  for (int i = 0; i < 50; ++i) {
    w->step();
    integral += w->state().power * cfg.control_dt();
  }
  EXPECT_GT(integral, 0.1);
  EXPECT_NEAR(w->state().energy - e0, integral, 1e-9 * integral);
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
  if (!std::filesystem::exists(kAuthors)) GTEST_SKIP() << "authors' URDF not found";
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

TEST(SimWheely, BlowUpsAreFlaggedAndNeverLeakNonFiniteValues) {
  SimConfig cfg;
  auto w = landed(cfg, 0.2);
  const State before = w->state();
  dBodySetLinearVel(w->body(0), 1e6, 0, 0);  // an absurd velocity, as a diverging solver would produce
  w->step();
  ASSERT_TRUE(w->blown_up());
  const State& s = w->state();
  EXPECT_EQ(s.step, before.step) << "the state is the last good one";
  for (double v : s.base_pos) EXPECT_TRUE(std::isfinite(v));
  for (double v : s.joint_vel) EXPECT_TRUE(std::isfinite(v));
  w->step();
  EXPECT_EQ(w->state().step, before.step) << "a blown-up world does not step until reset";
  w->reset(Spawn{});
  EXPECT_FALSE(w->blown_up());
  w->step();
  EXPECT_EQ(w->state().step, 1);
}
