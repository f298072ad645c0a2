// The second engine (lib/sim/mujoco_world): the same robot standing, driving and sensing as in ODE, the terrain
// where the tile says, the PD within its effort; where it parts from ODE (a slide's lift, the turn rate at speed);
// and, in a build without MuJoCo, the one-line refusal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "io/bad_value.hpp"
#include "app/cli.hpp"
#include "sim/mujoco_settings.hpp"
#include "robot/wheely.hpp"
#include "sim/simulator.hpp"
#include "sim/world.hpp"
#include "task/goal_env.hpp"
#include "terrain/terrain.hpp"
#include "../test_support.hpp"
#ifdef WHEELY_MUJOCO
#include "sim/mujoco_world.hpp"
#endif

using namespace wh;
using namespace wh::sim;

TEST(SimEngine, NamesAndSettings) {
  EXPECT_EQ(parse_engine("ode"), Engine::Ode);
  EXPECT_STREQ(engine_name(Engine::Mujoco), "mujoco");
  EXPECT_NE(wh::test::error_of<UsageError>([] { parse_engine("bullet"); }).find("expected ode or mujoco"),
            std::string::npos);
  const MujocoSettings s = parse_mujoco_settings("armature=0.001,condim=4,elliptic=1");
  EXPECT_EQ(s.armature, 0.001);
  EXPECT_EQ(s.condim, 4);
  EXPECT_TRUE(s.elliptic);
  EXPECT_EQ(mujoco_settings_text(s), "armature=0.001,condim=4,elliptic=1");
  EXPECT_EQ(mujoco_settings_text(MujocoSettings{}), "");
  EXPECT_NE(wh::test::error_of<UsageError>([] { parse_mujoco_settings("stiffness=3"); }).find("expected KEY=VALUE"),
            std::string::npos);
  EXPECT_NE(wh::test::error_of<UsageError>([] { parse_mujoco_settings("condim=2.5"); }).find("a whole number"),
            std::string::npos);
  EXPECT_NE(wh::test::error_of<UsageError>([] { parse_mujoco_settings("armature=-1"); }).find("from 0 to 1"),
            std::string::npos);
}

#ifndef WHEELY_MUJOCO

TEST(SimEngine, MujocoIsRefusedInABuildWithoutIt) {
  EXPECT_FALSE(engine_available(Engine::Mujoco));
  EXPECT_NE(wh::test::error_of<UsageError>([] { parse_engine("mujoco"); }).find("this build has no MuJoCo"),
            std::string::npos);
  EXPECT_NE(wh::test::error_of<UsageError>([] {
              make_simulator(Engine::Mujoco, wh::test::wheely(), SimConfig{}, Ground::plane(0), 1);
            }).find("no MuJoCo"),
            std::string::npos);
}

#else

namespace {

// One tile of a terrain type at a level, from the terrain generator.
terrain::TerrainSet tile(terrain::Type type, terrain::Direction dir, int level) {
  terrain::GridSpec spec;
  spec.type = type;
  spec.direction = dir;
  spec.rows = 1;
  spec.cols = 1;
  spec.first_level = level;
  spec.seed = 11;
  return terrain::generate_grid(spec, terrain::read_levels(app::share_path("terrains/levels.csv")));
}

// `seconds` of control steps holding the default pose with every wheel at `wheel` rad/s (forward), the left ones
// (FL_W, BL_W) `differential` rad/s below it and the right ones that much above it.
void drive(Simulator& w, double wheel, double seconds, double differential = 0) {
  std::vector<double> targets(w.joint_map().default_pos);
  const std::vector<double> signs = robot::forward_wheel_signs(w.model());
  for (size_t k = 0; k < targets.size(); ++k)
    if (w.joint_map().velocity_control[k])
      targets[k] = signs[k] * (wheel + (w.joint_map().names[k][1] == 'L' ? -differential : differential));
  w.set_targets(targets.data());
  const int n = static_cast<int>(std::lround(seconds / w.config().control_dt()));
  for (int i = 0; i < n; ++i) w.step();
}

// Pushed to `speed` forward with its wheels held still, so that they slide: the base's highest rise above where it
// stood and the control steps on which a wheel was off the ground, over the next half second.
struct Slide { double rise = 0; int steps_off = 0; };
Slide slide(Simulator& w, double speed) {
  drive(w, 0, 1);
  const double z0 = w.state().base_pos[2];
  w.push_base(speed, 0);
  Slide out;
  const robot::Model& m = w.model();
  for (int i = 0; i < 25; ++i) {
    w.step();
    out.rise = std::max(out.rise, w.state().base_pos[2] - z0);
    for (size_t b = 0; b < m.bodies.size(); ++b)
      if (m.bodies[b].name.find("wheel") != std::string::npos && !w.state().body_contact[b]) {
        ++out.steps_off;
        break;
      }
  }
  return out;
}

// The mean yaw rate (rad/s) over the second half second of a turn (drive's `differential` about `forward` rad/s),
// after 1.5 s straight at `forward`.
double turn_rate(Simulator& w, double forward, double differential) {
  drive(w, 0, 1);
  drive(w, forward, 1.5);
  drive(w, forward, 0.5, differential);
  double sum = 0;
  for (int i = 0; i < 25; ++i) {
    w.step();
    sum += w.state().base_ang_vel[2];
  }
  return sum / 25;
}

}  // namespace

TEST(SimMujoco, StandsAtOdesHeightOnItsWheels) {
  SimConfig cfg;
  World ode(wh::test::wheely(), cfg, Ground::plane(0), 7);
  MujocoWorld mj(wh::test::wheely(), cfg, Ground::plane(0));
  ode.reset(Spawn{});
  mj.reset(Spawn{});
  drive(ode, 0, 3);
  drive(mj, 0, 3);
  ASSERT_FALSE(mj.blown_up());
  const State& s = mj.state();
  EXPECT_NEAR(s.base_pos[2], ode.state().base_pos[2], 0.003) << "ODE " << ode.state().base_pos[2];
  // MuJoCo's soft contact lets the landing rebound (ODE's does not), and its soft friction lets the wheels creep
  // under the legs' splay: a few centimetres and about a degree of hip, where ODE holds both.
  EXPECT_LT(std::hypot(s.base_pos[0], s.base_pos[1]), 0.08) << "drift";
  const robot::Model& m = mj.model();
  const double weight = m.total_mass() * cfg.gravity;
  for (size_t b = 0; b < m.bodies.size(); ++b)
    EXPECT_EQ(s.body_contact[b] != 0, m.bodies[b].name.find("wheel") != std::string::npos) << m.bodies[b].name;
  EXPECT_NEAR(s.ground_force[2], weight, 0.01 * weight);
  EXPECT_NEAR(s.projected_gravity[2], -1.0, 1e-3);
  EXPECT_NEAR(s.imu_lin_acc[2], cfg.gravity, 0.05);
  EXPECT_EQ(s.self_contacts, 0);
  for (size_t k = 0; k < 12; ++k) EXPECT_NEAR(s.joint_pos[k], ode.state().joint_pos[k], 0.035) << k;
}

TEST(SimMujoco, NoSlipHoldsTheHipsAsOdesFrictionDoes) {
  SimConfig cfg;
  World ode(wh::test::wheely(), cfg, Ground::plane(0), 7);
  MujocoSettings s;
  s.noslip_iterations = 20;
  MujocoWorld mj(wh::test::wheely(), cfg, Ground::plane(0), s);
  MujocoWorld creeping(wh::test::wheely(), cfg, Ground::plane(0));
  drive(ode, 0, 3);
  drive(mj, 0, 3);
  drive(creeping, 0, 3);
  for (size_t k = 0; k < 12; ++k) {
    const double held = std::abs(mj.state().joint_pos[k] - ode.state().joint_pos[k]);
    const double crept = std::abs(creeping.state().joint_pos[k] - ode.state().joint_pos[k]);
    EXPECT_LT(held, 0.01) << k;
    if (crept > 0.01) EXPECT_LT(held, crept / 3) << k;
  }
}

// The modelling difference that takes the flat expert from 100 % in ODE to 21 % in MuJoCo (docs/sim2sim.md): ODE's
// Coulomb contact brakes a sliding wheel without lifting it, at any friction; MuJoCo's soft contact turns the slide
// into a lift that throws the robot up (1.5 cm at 2 m/s, wheels off the ground on 10 of 25 steps); on wheels of
// lower friction it rises less (though off the ground as often).
TEST(SimMujoco, ASlidingRobotIsThrownUpWhereOdesStaysOnItsWheels) {
  for (double speed : {1.0, 2.0, 3.0}) {
    for (double friction : {0.3, 1.0}) {
      SimConfig cfg;
      cfg.friction = friction;
      World ode(wh::test::wheely(), cfg, Ground::plane(0), 7);
      const Slide o = slide(ode, speed);
      EXPECT_LT(o.rise, 0.003) << speed << " m/s, friction " << friction;
      EXPECT_EQ(o.steps_off, 0) << speed << " m/s, friction " << friction;
    }
    if (speed < 2) continue;
    SimConfig cfg;
    MujocoWorld mj(wh::test::wheely(), cfg, Ground::plane(0));
    MujocoSettings low;
    low.wheel_friction = 0.3;
    MujocoWorld mj_low(wh::test::wheely(), cfg, Ground::plane(0), low);
    const Slide j = slide(mj, speed), l = slide(mj_low, speed);
    ASSERT_FALSE(mj.blown_up());
    ASSERT_FALSE(mj_low.blown_up());
    EXPECT_GT(j.rise, 0.01) << speed;
    EXPECT_GE(j.steps_off, 5) << speed;
    EXPECT_LT(l.rise, j.rise / 2) << speed;
  }
}

// What the stairs-up expert and the climber part on (docs/sim2sim.md): standing, the wheels turn the robot as fast in
// MuJoCo as in ODE; driving at 2 m/s, at least a quarter slower in MuJoCo (a third, measured), so a policy that
// steers for ODE corrects its line to the goal too late.
TEST(SimMujoco, TurnsLessAtSpeedThanOdeDoes) {
  SimConfig cfg;
  for (double forward : {0.0, 40.0}) {
    World ode(wh::test::wheely(), cfg, Ground::plane(0), 7);
    MujocoWorld mj(wh::test::wheely(), cfg, Ground::plane(0));
    const double o = turn_rate(ode, forward, 10), j = turn_rate(mj, forward, 10);
    ASSERT_FALSE(mj.blown_up());
    EXPECT_GT(o, 1.5) << forward;
    if (forward == 0) EXPECT_NEAR(j, o, 0.1 * o);
    else EXPECT_LT(j, 0.75 * o);
  }
}

TEST(SimMujoco, DrivesAtWheelSpeedTimesRadius) {
  for (double wheel : {5.0, 10.0}) {
    SimConfig cfg;
    MujocoWorld mj(wh::test::wheely(), cfg, Ground::plane(0));
    drive(mj, 0, 1);
    const double x0 = mj.state().base_pos[0];
    drive(mj, wheel, 1);  // up to speed
    const double x1 = mj.state().base_pos[0];
    drive(mj, wheel, 2);
    ASSERT_FALSE(mj.blown_up());
    EXPECT_NEAR((mj.state().base_pos[0] - x1) / 2, wheel * 0.05, 0.05 * wheel * 0.05) << wheel;
    EXPECT_GT(x1, x0);
  }
}

TEST(SimMujoco, HeightfieldAndStairsSitWhereTheTileSays) {
  SimConfig cfg;
  const terrain::TerrainSet rough = tile(terrain::Type::Rough, terrain::Direction::Up, 8);
  std::shared_ptr<const Ground> g = Ground::from_pieces(rough.world(0), cfg.floor_depth);
  ASSERT_EQ(g->heightfield_count(), 1u);
  MujocoWorld mj(wh::test::wheely(), cfg, g);
  const terrain::Heightfield& h = g->heightfield(0);
  const mjModel* m = mj.mj_model();
  double worst = 0;
  // Straight down onto every 7th sample (the robot's geoms excluded: group filter by body, none hit from 10 m).
  for (int j = 0; j < h.ny; j += 7)
    for (int i = 0; i < h.nx; i += 7) {
      const mjtNum from[3] = {h.x0 + i * h.cell, h.y0 + j * h.cell, 10}, down[3] = {0, 0, -1};
      int geom = -1;
      const mjtNum d = mj_ray(m, mj.mj_data(), from, down, nullptr, 1, mj_name2id(m, mjOBJ_BODY, "base"), &geom);
      ASSERT_GE(geom, 0);
      worst = std::max(worst, std::abs((10 - d) - h.at(i, j)));
    }
  EXPECT_LT(worst, 1e-4) << "heightfield samples, m";

  const terrain::TerrainSet stairs = tile(terrain::Type::Stairs, terrain::Direction::Up, 10);
  std::shared_ptr<const Ground> sg = Ground::from_pieces(stairs.world(0), cfg.floor_depth);
  MujocoWorld ms(wh::test::wheely(), cfg, sg);
  ASSERT_GT(sg->boxes().size(), 3u);
  for (const terrain::Box& b : sg->boxes()) {
    const mjtNum from[3] = {b.center[0], b.center[1], 10}, down[3] = {0, 0, -1};
    int geom = -1;
    const int robot = mj_name2id(ms.mj_model(), mjOBJ_BODY, "base");
    const mjtNum d = mj_ray(ms.mj_model(), ms.mj_data(), from, down, nullptr, 1, robot, &geom);
    // A box under a taller one is hidden; every top seen is some box's top.
    bool some_top = false;
    for (const terrain::Box& o : sg->boxes()) some_top = some_top || std::abs((10 - d) - o.top()) < 1e-9;
    EXPECT_TRUE(some_top) << "ray at " << b.center[0] << ", " << b.center[1] << " met z " << 10 - d;
  }
}

TEST(SimMujoco, TorquesStayWithinEffortUnderRandomActions) {
  SimConfig cfg;
  const terrain::TerrainSet stairs = tile(terrain::Type::Stairs, terrain::Direction::Up, 6);
  MujocoWorld mj(wh::test::wheely(), cfg, Ground::from_pieces(stairs.world(0), cfg.floor_depth));
  Spawn sp;
  sp.ground = stairs.pieces[0].spawn.centre();
  mj.reset(sp);
  Rng rng(5);
  std::vector<double> a(mj.action_size());
  int at_effort = 0;
  for (int step = 0; step < 150; ++step) {
    for (double& v : a) v = rng.uniform(-4, 4);
    mj.set_action(a.data());
    mj.step();
    ASSERT_FALSE(mj.blown_up()) << step;
    for (size_t k = 0; k < a.size(); ++k) {
      const double effort = mj.model().joints[mj.joint_map().model_joint[k]].effort;
      EXPECT_LE(std::abs(mj.state().joint_torque[k]), effort * (1 + 1e-9));
      at_effort += std::abs(mj.state().joint_torque[k]) > effort * (1 - 1e-9);
    }
  }
  EXPECT_GT(at_effort, 0) << "saturating actions meet the effort";
  EXPECT_GT(mj.resteps(), 0);
}

TEST(SimMujoco, MotorsHoldTheirRatedSpeedInTheAir) {
  SimConfig cfg;
  MujocoWorld mj(wh::test::wheely(), cfg, Ground::plane(0));
  Spawn sp;
  sp.height = 3;  // 0.7 s of free fall: the legs swing with nothing but the motors on them
  mj.reset(sp);
  std::vector<double> a(mj.action_size(), 0.0);
  double fastest = 0;
  for (int step = 0; step < 30; ++step) {
    for (size_t k = 0; k < 12; ++k) a[k] = (step / 8) % 2 ? 4.0 : -4.0;  // knees, hips back and forth at full effort
    mj.set_action(a.data());
    mj.step();
    ASSERT_GT(mj.state().base_pos[2], 0.4) << "still in the air";
    for (size_t k = 0; k < 12; ++k) fastest = std::max(fastest, std::abs(mj.state().joint_vel[k]));
  }
  EXPECT_GT(fastest, 8.0) << "reached the rated speed";
  EXPECT_LT(fastest, 8.06 * 1.02) << "and held it";
}

TEST(SimMujoco, TheTaskSeesTheSameObservationAtSpawn) {
  const terrain::TerrainSet flat = tile(terrain::Type::Flat, terrain::Direction::None, 1);
  auto ground = Ground::from_pieces(flat.world(0), 2.0);
  task::TaskConfig t;
  t.randomize_friction = t.randomize_base_mass = t.obs_noise = t.push_robots = false;
  task::GoalEnv ode(wh::test::wheely(), SimConfig{}, t, 9);
  task::GoalEnv mj(wh::test::wheely(), SimConfig{}, t, 9, Engine::Mujoco);
  ode.reset(flat.pieces[0], ground, 1);
  mj.reset(flat.pieces[0], ground, 1);
  EXPECT_EQ(mj.sim().engine(), Engine::Mujoco);
  for (int i = 0; i < task::kObsSize; ++i) EXPECT_NEAR(mj.observation()[i], ode.observation()[i], 1e-6) << i;
  EXPECT_NE(wh::test::error_of([&] { (void)mj.world(); }).find("runs in mujoco"), std::string::npos);
  // Landed and standing a second later, on the spawn strip's centre line, in both.
  float zero[task::kActionSize] = {};
  for (int i = 0; i < 50; ++i) {
    ode.step(zero);
    mj.step(zero);
  }
  EXPECT_LT(mj.sim().state().projected_gravity[2], -0.99);
  EXPECT_LT(ode.sim().state().projected_gravity[2], -0.99);
  EXPECT_NEAR(mj.goal_distance(), ode.goal_distance(), 0.15);
}

// The actuators' errors are not modelled in MuJoCo yet: each one refused by name, none run without it; the IMU's
// biases and the pushes are the task's, and run.
TEST(SimMujoco, RefusesTheActuatorErrorsItDoesNotModel) {
  MujocoWorld mj(wh::test::wheely(), SimConfig{}, Ground::plane(0));
  mj.set_actuator_errors(ActuatorErrors{});  // none: accepted
  mj.reserve_action_delay(20);
  EXPECT_THROW(mj.reserve_action_delay(-1), UsageError);
  ActuatorErrors e;
  e.delay_steps = 4;
  EXPECT_NE(wh::test::error_of<UsageError>([&] { mj.set_actuator_errors(e); }).find("action delay"),
            std::string::npos);
  e = ActuatorErrors{};
  e.viscous.assign(12, 0.01);
  EXPECT_NE(wh::test::error_of<UsageError>([&] { mj.set_actuator_errors(e); }).find("viscous"), std::string::npos);
  EXPECT_FALSE(mj.actuator_errors().any());

  const terrain::TerrainSet flat = tile(terrain::Type::Flat, terrain::Direction::None, 1);
  auto ground = Ground::from_pieces(flat.world(0), 2.0);
  task::TaskConfig t;
  t.hardware.imu_gyro_bias = 0.1;
  t.push_robots = t.push_impulse = true;
  t.push_interval_s = 0.1;
  task::GoalEnv env(wh::test::wheely(), SimConfig{}, t, 9, Engine::Mujoco);
  env.reset(flat.pieces[0], ground, 1);
  float zero[task::kActionSize] = {};
  for (int i = 0; i < 20; ++i) env.step(zero);
  EXPECT_FALSE(env.sim().blown_up());
  t.hardware.kp_error = 0.1;
  task::GoalEnv refused(wh::test::wheely(), SimConfig{}, t, 9, Engine::Mujoco);
  EXPECT_NE(wh::test::error_of<UsageError>([&] { refused.reset(flat.pieces[0], ground, 1); }).find("kp errors"),
            std::string::npos);
}

#endif
