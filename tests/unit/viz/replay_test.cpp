// Reading a replay (lib/viz/replay): link poses from the stream by forward kinematics agree with the simulator's
// own bodies, the terrain a rollout header describes is the one terrain-gen made, and bad input is refused.
#include <gtest/gtest.h>

#include <filesystem>

#include <ode/ode.h>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "io/stream.hpp"
#include "robot/model.hpp"
#include "sim/ode_runtime.hpp"
#include "sim/trajectory.hpp"
#include "sim/world.hpp"
#include "terrain/terrain.hpp"
#include "viz/replay.hpp"

using namespace wh;

namespace {

const std::string kWheely = std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf";
const std::string kLevels = std::string(WHEELY_SOURCE_DIR) + "/share/terrains/levels.csv";

std::shared_ptr<const robot::Model> wheely() {
  static auto m = std::make_shared<const robot::Model>(robot::load_urdf(kWheely));
  return m;
}

// A scratch directory per test.
std::string scratch(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("wheely_viz_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

// The link frame of body i as ODE holds it (ODE places a body at its centre of mass).
robot::Transform ode_link_frame(const sim::World& w, size_t i) {
  dBodyID b = w.body(i);
  const dReal* p = dBodyGetPosition(b);
  const dReal* R = dBodyGetRotation(b);
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R[4 * r + c];
  robot::Transform t = robot::Transform::Identity();
  t.linear() = m;
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]) - m * w.model().bodies[i].com;
  return t;
}

// Drives Wheely with random actions on the plane, writing a trajectory; returns every step's ODE link frames.
std::vector<std::vector<robot::Transform>> simulate(const std::string& path, int steps, uint64_t seed) {
  sim::ode::ensure_initialized();
  sim::SimConfig cfg;
  sim::World w(wheely(), cfg, sim::Ground::plane(0), seed);
  w.reset(sim::Spawn{});
  io::Writer out(path);
  io::StreamHeader h;
  h.format = sim::kTrajectoryFormat;
  h.version_major = sim::kTrajectoryMajor;
  h.version_minor = sim::kTrajectoryMinor;
  h.producer = "replay_test";
  h.extra = sim::trajectory_header(w);
  h.extra.put("terrain", "plane");
  out.write_header(h);
  std::vector<std::vector<robot::Transform>> truth;
  Rng rng(seed);
  std::vector<double> act(w.action_size());
  for (int s = 0; s < steps; ++s) {
    if (s > 0) {
      for (size_t k = 0; k < act.size(); ++k) act[k] = (k < 12 ? 2.0 : 20.0) * (rng.uniform() - 0.5);
      w.set_action(act.data());
      w.step();
    }
    out.write(sim::state_record(w, {}, s > 0 ? act.data() : nullptr));
    std::vector<robot::Transform> frames;
    for (size_t i = 0; i < w.model().bodies.size(); ++i) frames.push_back(ode_link_frame(w, i));
    truth.push_back(frames);
  }
  out.commit();
  return truth;
}

viz::ReplayOptions options(const std::string& input) {
  viz::ReplayOptions o;
  o.input = input;
  o.robot = kWheely;
  return o;
}

}  // namespace

// Every link of every frame is where the simulator had it: forward kinematics of the recorded base pose and
// joint angles reproduces ODE's bodies (to its joint-constraint error, 0.9 mm here), wheels spinning included.
TEST(Replay, LinkPosesMatchTheSimulatorsBodies) {
  const std::string dir = scratch("fk");
  const auto truth = simulate(dir + "/traj.mp", 60, 3);
  const viz::Replay r = viz::read_replay(options(dir + "/traj.mp"));
  ASSERT_EQ(r.frames.size(), truth.size());
  EXPECT_EQ(r.format, "wheely.trajectory");
  EXPECT_TRUE(r.ground.empty());  // the plane
  double worst_pos = 0, worst_rot = 0;
  for (size_t f = 0; f < truth.size(); ++f) {
    ASSERT_EQ(r.frames[f].bodies.size(), truth[f].size());
    for (size_t b = 0; b < truth[f].size(); ++b) {
      const robot::Transform& got = r.frames[f].bodies[b];
      const robot::Transform& want = truth[f][b];
      worst_pos = std::max(worst_pos, (got.translation() - want.translation()).norm());
      worst_rot = std::max(worst_rot, Eigen::AngleAxisd(got.linear().transpose() * want.linear()).angle());
    }
  }
  EXPECT_LT(worst_pos, 2e-3) << "a link is drawn more than 2 mm from the simulator's body";
  EXPECT_LT(worst_rot, 1e-2) << "a link is drawn turned from the simulator's body";
  // The robot moved, so the comparison covers more than the spawn pose.
  const Eigen::Vector3d wheel0 = r.frames.front().bodies.back().translation();
  const Eigen::Vector3d wheel1 = r.frames.back().bodies.back().translation();
  EXPECT_GT((wheel1 - wheel0).norm(), 0.01);
  std::filesystem::remove_all(dir);
}

// A rollout header's terrain description regenerates exactly the pieces terrain-gen wrote (course and grid).
TEST(Replay, TerrainFromDescriptionIsTheGeneratedTerrain) {
  const terrain::LevelTable levels = terrain::read_levels(kLevels);
  terrain::CourseSpec course = terrain::parse_course("flat@2,stairs-up:3@3,rough-down:4@3,slope-up:2@2");
  course.seed = 11;
  terrain::GridSpec grid;
  grid.type = terrain::Type::Rough;
  grid.direction = terrain::Direction::Up;
  grid.rows = 2;
  grid.cols = 2;
  grid.seed = 5;
  for (const terrain::TerrainSet& made : {terrain::generate_course(course, levels), terrain::generate_grid(grid, levels)}) {
    const std::string bytes = terrain::header_extra(made).bytes();
    msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
    const io::Fields d(oh.get(), "test");
    const terrain::TerrainSet again = viz::terrain_from_description(d);
    ASSERT_EQ(again.pieces.size(), made.pieces.size());
    for (size_t i = 0; i < made.pieces.size(); ++i)
      EXPECT_EQ(terrain::to_record(again.pieces[i]).bytes(), terrain::to_record(made.pieces[i]).bytes()) << "piece " << i;
  }
}

// From a rollout stream of several episodes: only the chosen episode's steps, its tile of the grid the header
// describes, the goal of its summary record, and the mixture's labels per frame.
TEST(Replay, RolloutEpisodeTileGoalAndMixtureLabels) {
  const std::string dir = scratch("rollout");
  terrain::GridSpec grid;
  grid.type = terrain::Type::Stairs;
  grid.direction = terrain::Direction::Up;
  grid.rows = 1;
  grid.cols = 3;
  const terrain::TerrainSet set = terrain::generate_grid(grid, terrain::read_levels(kLevels));
  {
    io::Writer out(dir + "/moe.mp");
    io::StreamHeader h;
    h.format = "wheely.rollout";
    h.version_minor = 3;
    h.producer = "replay_test";
    h.extra.put("controller", "moe").put("robot", "wheely");
    std::vector<std::string> names;
    for (const robot::Joint& j : wheely()->joints) names.push_back(j.name);
    h.extra.put("joint_names", names).put("terrain", terrain::header_extra(set)).put("control_dt", 0.02);
    out.write_header(h);
    for (int e = 0; e < 3; ++e) {
      for (int s = 1; s <= 4; ++s) {
        io::Map r;
        r.put("kind", "step").put("episode", e).put("t", 0.02 * s).put("step", s);
        r.put("terrain", "stairs").put("terrain_kind", s < 3 ? "flat" : "stairs-up").put("level", 1).put("tile", 0);
        r.put("base_pos", std::array<double, 3>{10.0 * e + 0.1 * s, 5, 0.15});
        r.put("base_quat", std::array<double, 4>{1, 0, 0, 0});
        r.put("joint_pos", std::vector<double>(16, 0.0));
        r.put("expert", s < 4 ? "flat" : "stairs-up");
        if (s > 1) r.put("selected", "stairs-up");
        out.write(r);
      }
      io::Map ep;
      ep.put("kind", "episode").put("episode", e).put("tile", e).put("goal", std::array<double, 3>{10.0 * e + 9.5, 5, 0.8});
      out.write(ep);
    }
    out.commit();
  }
  viz::ReplayOptions o = options(dir + "/moe.mp");
  o.episode = 1;
  const viz::Replay r = viz::read_replay(o);
  ASSERT_EQ(r.frames.size(), 4u);
  EXPECT_EQ(r.episode, 1);
  EXPECT_EQ(r.controller, "moe");
  EXPECT_TRUE(r.mixture);
  EXPECT_DOUBLE_EQ(r.frames[0].base_pos[0], 10.1);
  EXPECT_DOUBLE_EQ(r.frames[0].bodies[0].translation().x(), 10.1);  // the root's frame is the base's
  EXPECT_EQ(r.frames[0].terrain_kind, "flat");
  EXPECT_EQ(r.frames[3].terrain_kind, "stairs-up");
  EXPECT_EQ(r.frames[0].expert, "flat");
  EXPECT_EQ(r.frames[0].selected, "");
  EXPECT_EQ(r.frames[3].expert, "stairs-up");
  EXPECT_EQ(r.frames[1].selected, "stairs-up");
  // The episode's own tile (1, from its summary), not the steps' label, and the summary's goal.
  ASSERT_EQ(r.ground.size(), 1u);
  EXPECT_EQ(r.ground[0].index, 1);
  EXPECT_EQ(terrain::to_record(r.ground[0]).bytes(), terrain::to_record(set.pieces[1]).bytes());
  ASSERT_TRUE(r.goal.has_value());
  EXPECT_DOUBLE_EQ((*r.goal)[0], 19.5);
  // Without -e: the first episode.
  EXPECT_EQ(viz::read_replay(options(dir + "/moe.mp")).frames[0].base_pos[0], 0.1);
  std::filesystem::remove_all(dir);
}

// What the page cannot be made from is refused with one line naming the stream and what was expected.
TEST(Replay, BadInputIsRefused) {
  const std::string dir = scratch("bad");
  simulate(dir + "/traj.mp", 3, 5);
  auto message = [](const viz::ReplayOptions& o) {
    try {
      viz::read_replay(o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Another robot: the stream's robot is not the URDF's.
  viz::ReplayOptions other = options(dir + "/traj.mp");
  other.robot = std::string(WHEELY_TEST_DATA) + "/pendulum.urdf";
  const std::string m1 = message(other);
  EXPECT_NE(m1.find("traj.mp: header 'robot_name': robot 'wheely'"), std::string::npos) << m1;
  EXPECT_NE(m1.find("--robot"), std::string::npos) << m1;
  // An episode the stream does not hold.
  viz::ReplayOptions missing = options(dir + "/traj.mp");
  missing.episode = 7;
  const std::string m2 = message(missing);
  EXPECT_NE(m2.find("no step records of episode 7"), std::string::npos) << m2;
  // A rollout summary without step records.
  {
    io::Writer out(dir + "/summary.mp");
    io::StreamHeader h;
    h.format = "wheely.rollout";
    h.version_minor = 3;
    h.producer = "replay_test";
    h.extra.put("controller", "bezier").put("robot", "wheely");
    std::vector<std::string> names(16);
    for (size_t k = 0; k < 16; ++k) names[k] = wheely()->joints[k].name;
    h.extra.put("joint_names", names);
    out.write_header(h);
    io::Map e;
    e.put("kind", "episode").put("episode", 0).put("tile", 0);
    out.write(e);
    out.commit();
  }
  const std::string m3 = message(options(dir + "/summary.mp"));
  EXPECT_NE(m3.find("summary.mp: no step records"), std::string::npos) << m3;
  // A stream of another format.
  {
    io::Writer out(dir + "/log.mp");
    io::StreamHeader h;
    h.format = "wheely.trainlog";
    h.version_minor = io::kTrainLogMinor;
    h.producer = "replay_test";
    out.write_header(h);
    out.commit();
  }
  const std::string m4 = message(options(dir + "/log.mp"));
  EXPECT_NE(m4.find("expected wheely.rollout or wheely.trajectory"), std::string::npos) << m4;
  std::filesystem::remove_all(dir);
}
