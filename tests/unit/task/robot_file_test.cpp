// Robot files: the shipped ones against their URDFs, the defaults of what a file leaves out, the settings it
// gives (and that a command line overrides), and a one-line error naming the file, line and key for each mistake.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "app/setting_flags.hpp"
#include "robot/wheely.hpp"
#include "sim/world.hpp"
#include "task/goal_env.hpp"
#include "task/robot_file.hpp"
#include "task/settings.hpp"
#include "task_test_util.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::task;

namespace {

const std::string kRobots = std::string(WHEELY_SOURCE_DIR) + "/robots";

// A Wheely robot file with `extra` appended and `drop`, `drop2` (lines, exactly) left out.
std::string wheely_text(const std::string& extra = "", const std::string& drop = "", const std::string& drop2 = "") {
  std::string t = test::read_file(kRobots + "/wheely.toml");
  for (const std::string& d : {drop, drop2}) {
    if (d.empty()) continue;
    const size_t at = t.find(d);
    EXPECT_NE(at, std::string::npos) << d;
    if (at != std::string::npos) t.erase(at, d.size());
  }
  return t + extra;
}

// The error a robot file's text gives, loaded over Wheely's URDF.
std::string load_error(const std::string& text) {
  return test::error_of([&] {
    robot_model(parse_robot_file(text, "bad.toml", kRobots), robot::load_urdf(kRobots + "/wheely.urdf"));
  });
}

robot::Model load_text(const std::string& text) {
  return robot_model(parse_robot_file(text, "t.toml", kRobots), robot::load_urdf(kRobots + "/wheely.urdf"));
}

}  // namespace

TEST(RobotFile, WheelysFileGivesTheConventionsOfItsBareUrdf) {
  const robot::Model bare = robot::load_urdf(kRobots + "/wheely.urdf");
  const robot::Model with = load_robot(kRobots + "/wheely.toml");
  ASSERT_TRUE(with.spec);
  EXPECT_FALSE(bare.spec);
  EXPECT_EQ(with.path, bare.path);
  const robot::JointMap a = robot::joint_map(bare), b = robot::joint_map(with);
  EXPECT_TRUE(b.wheely);
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.model_joint, b.model_joint);
  EXPECT_EQ(a.velocity_control, b.velocity_control);
  // Bit for bit: degrees in the file are converted as the built-in pose was computed.
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a.default_pos[k], b.default_pos[k]) << a.names[k];
}

TEST(RobotFile, WheelysFileGivesTheBuiltInSettings) {
  const robot::Model m = load_robot(kRobots + "/wheely.toml");
  sim::SimConfig sim;
  TaskConfig task;
  apply_robot_settings(m, sim, &task);
  EXPECT_EQ(to_map(sim).bytes(), to_map(sim::SimConfig{}).bytes());
  EXPECT_EQ(to_map(task).bytes(), to_map(TaskConfig{}).bytes());
}

TEST(RobotFile, TheGoalTaskEndsOnTheSameBodiesWithWheelysFile) {
  // The same fall and collision bodies as the bare URDF's name rules: one episode step for step the same.
  sim::SimConfig sim;
  TaskConfig task;
  task.randomize_friction = task.randomize_base_mass = false;
  auto bare = std::make_shared<const robot::Model>(robot::load_urdf(kRobots + "/wheely.urdf"));
  auto with = std::make_shared<const robot::Model>(load_robot(kRobots + "/wheely.toml"));
  GoalEnv a(bare, sim, task, 3), b(with, sim, task, 3);
  const terrain::Piece tile = task_test::flat_tile(0, 3);
  a.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  b.reset(tile, sim::Ground::from_piece(tile, 2.0), 1);
  // Legs thrown about until it falls: the collision and termination terms come from the bodies compared here.
  std::vector<float> act(kActionSize);
  for (int k = 0; k < kActionSize; ++k) act[k] = static_cast<float>((k % 5) - 2) * 3.0f;
  bool ended = false;
  for (int t = 0; t < 300 && !ended; ++t) {
    const StepResult ra = a.step(act.data()), rb = b.step(act.data());
    EXPECT_EQ(ra.terms, rb.terms) << t;
    EXPECT_EQ(ra.done, rb.done) << t;
    ended = ra.done;
  }
}

TEST(RobotFile, LeftOutKeysTakeTheirDefaults) {
  const std::string minimal =
      "urdf = \"wheely.urdf\"\n[joints]\n"
      "legs = [\"FL_HU\", \"FL_HL\", \"FL_K\", \"FR_HU\", \"FR_HL\", \"FR_K\", \"BL_HU\", \"BL_HL\", \"BL_K\", "
      "\"BR_HU\", \"BR_HL\", \"BR_K\"]\nwheels = [\"FL_W\", \"FR_W\", \"BL_W\", \"BR_W\"]\n";
  const RobotFile f = parse_robot_file(minimal, "min.toml", kRobots);
  EXPECT_TRUE(f.settings.empty());
  EXPECT_TRUE(f.effort.empty());
  const robot::Model m = robot_model(f, robot::load_urdf(kRobots + "/wheely.urdf"));
  // No pose: every joint at 0 clamped into its limits (the knees' ranges end at 0, the upper legs' start there).
  for (size_t k = 0; k < m.spec->joints.size(); ++k) {
    const robot::Joint& j = m.joints[robot::joint_map(m).model_joint[k]];
    EXPECT_EQ(m.spec->default_pos[k], j.limited ? std::clamp(0.0, j.lower, j.upper) : 0.0) << j.name;
  }
  // No contacts: the base alone ends an episode.
  ASSERT_EQ(m.spec->fall_bodies.size(), 1u);
  EXPECT_EQ(m.spec->fall_bodies[0], m.bodies[0].name);
  sim::SimConfig sim;
  apply_robot_settings(m, sim, nullptr);
  EXPECT_EQ(to_map(sim).bytes(), to_map(sim::SimConfig{}).bytes());
}

TEST(RobotFile, SettingsAndLimitsApply) {
  const robot::Model m = load_text(wheely_text("[limits.effort]\nFL_W = 1.5\n[limits.velocity]\nBR_K = 3\n"));
  EXPECT_EQ(m.joints[m.joint_index("FL_W")].effort, 1.5);
  EXPECT_EQ(m.joints[m.joint_index("BR_K")].velocity, 3.0);
  EXPECT_EQ(m.joints[m.joint_index("BR_W")].effort, 3.43);  // the URDF's where the file gives none
  const robot::Model g = load_robot(kRobots + "/go2w.toml");
  sim::SimConfig sim;
  TaskConfig task;
  apply_robot_settings(g, sim, &task);
  EXPECT_EQ(sim.leg_kp, 80);
  EXPECT_EQ(sim.leg_kd, 2);
  EXPECT_EQ(sim.spawn_height, 0.42);
  const robot::JointMap map = robot::joint_map(g);
  EXPECT_EQ(map.names[1], "FL_thigh_joint");
  EXPECT_EQ(map.names[12], "FL_foot_joint");
  EXPECT_EQ(map.default_pos[1], 0.8);
  EXPECT_EQ(map.default_pos[2], -1.5);
  EXPECT_TRUE(map.velocity_control[15]);
  EXPECT_FALSE(map.velocity_control[11]);
}

TEST(RobotFile, TheCommandLineWinsOverTheFile) {
  CLI::App app;
  sim::SimConfig sim;
  TaskConfig task;
  wh::app::add_sim_options(app, sim);
  wh::app::add_task_options(app, task);
  const char* argv[] = {"p", "--leg-kp", "33"};
  app.parse(3, const_cast<char**>(argv));
  wh::app::apply_robot_settings(kRobots + "/go2w.toml", app, sim, &task);
  EXPECT_EQ(sim.leg_kp, 33);  // given
  EXPECT_EQ(sim.leg_kd, 2);   // the file's
  EXPECT_EQ(app.get_option("--leg-kd")->get_default_str(), "2");  // what a header records as its default
}

TEST(RobotFile, MistakesAreOneLineErrorsNamingFileLineAndKey) {
  struct Case {
    std::string text, want;
  };
  const std::vector<Case> cases{
      {wheely_text("", "urdf = \"wheely.urdf\"\n"), "bad.toml: urdf: missing: expected the URDF's path"},
      {wheely_text("", "wheels = [\"FL_W\", \"FR_W\", \"BL_W\", \"BR_W\"]\n"),
       "bad.toml: joints.wheels: expected the 4 wheel joints in action order (FL, FR, BL, BR), got none"},
      {wheely_text("[limits.effort]\nFL_X = 2\n"), "bad.toml: limits.effort.FL_X: joint 'FL_X' is not a moving joint of"},
      {wheely_text("[limits.effort]\nFL_W = -2\n"), "expected a limit > 0, got -2"},
      {wheely_text("[spawn2]\nheight = 1\n"), "bad.toml:"},
      {wheely_text("[action_scales]\nlegss = 1\n"), "action_scales.legss: unknown key: expected one of urdf,"},
      {wheely_text("", "leg_kp = 20\n") + "[gains]\nleg_kp = abc\n", "gains.leg_kp: expected a finite number, got 'abc'"},
      {wheely_text("", "leg_kp = 20\n") + "[gains]\nleg_kp = -1\n", "gains.leg_kp: expected a number in [0, 10000], got -1"},
      {wheely_text("", "height = 0.375\n") + "[spawn]\nheight = 20\n", "spawn.height: expected a number in [0, 10], got 20"},
      {wheely_text("[joints]\ndefault_pose = [0, 0]\n"), "give the default pose once"},
      {wheely_text("", "default_pose_deg = [-5, 30, -60, 5, -30, 60, -5, 30, -60, 5, -30, 60]\n") +
           "[joints]\ndefault_pose = [0, 1]\n",
       "expected 12 leg angles (or 16 with the wheels'), got 2"},
      {wheely_text("", "default_pose_deg = [-5, 30, -60, 5, -30, 60, -5, 30, -60, 5, -30, 60]\n") +
           "[joints]\ndefault_pose = [0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n",
       "joints.default_pose: FL_HL at 9 rad is outside its limits [0, 3.14159]"},
      {wheely_text("", "legs = [\"FL_HU\", \"FL_HL\", \"FL_K\", \"FR_HU\", \"FR_HL\", \"FR_K\", \"BL_HU\", \"BL_HL\", \"BL_K\", "
                       "\"BR_HU\", \"BR_HL\", \"BR_K\"]\n") +
           "[joints]\nlegs = [\"FL_HU\", \"FL_HL\", \"FL_K\", \"FR_HU\", \"FR_HL\", \"FR_K\", \"BL_HU\", \"BL_HL\", "
           "\"BL_K\", \"BR_HU\", \"BR_HL\", \"FL_W\"]\n",
       "joint 'FL_W' is named twice"},
      {wheely_text("", "wheels = [\"FL_W\", \"FR_W\", \"BL_W\", \"BR_W\"]\n") +
           "[joints]\nwheels = [\"FL_W\", \"FR_W\", \"BL_W\", \"BR_K\"]\n",
       "joints.wheels: joint 'BR_K' is named twice"},
      {wheely_text("", "legs = [\"FL_HU\", \"FL_HL\", \"FL_K\", \"FR_HU\", \"FR_HL\", \"FR_K\", \"BL_HU\", \"BL_HL\", \"BL_K\", "
                       "\"BR_HU\", \"BR_HL\", \"BR_K\"]\n", "wheels = [\"FL_W\", \"FR_W\", \"BL_W\", \"BR_W\"]\n") +
           "[joints]\nlegs = [\"FL_HU\", \"FL_HL\", \"FL_K\", \"FR_HU\", \"FR_HL\", \"FR_K\", \"BL_HU\", \"BL_HL\", "
           "\"BL_K\", \"BR_HU\", \"BR_HL\", \"BR_W\"]\nwheels = [\"FL_W\", \"FR_W\", \"BL_W\", \"BR_K\"]\n",
       "joints.legs: joint 'BR_W' is continuous: expected a revolute or prismatic leg joint"},
      {wheely_text("", "fall = [\"base\", \"FL_upper_leg\", \"FR_upper_leg\", \"BL_upper_leg\", \"BR_upper_leg\"]\n") +
           "[contacts]\nfall = [\"tail\"]\n",
       "bad.toml: contacts.fall: 'tail' is not a link of"},
  };
  for (const Case& c : cases) {
    const std::string e = load_error(c.text);
    EXPECT_NE(e.find(c.want), std::string::npos) << "want: " << c.want << "\n got: " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

TEST(RobotFile, ErrorsNameTheLine) {
  const std::string text = wheely_text("", "leg_kp = 20\n") + "[gains]\nleg_kp = -1\n";
  int line = 1;
  for (char ch : text.substr(0, text.find("leg_kp = -1"))) line += ch == '\n';
  EXPECT_NE(load_error(text).find("bad.toml:" + std::to_string(line) + ": gains.leg_kp:"), std::string::npos)
      << load_error(text);
}

TEST(RobotFile, AMissingFileOrUrdfIsNamed) {
  EXPECT_NE(test::error_of([] { read_robot_file("/nonexistent/r.toml"); }).find("/nonexistent/r.toml"), std::string::npos);
  const std::string dir = test::temp_dir("robot_file");
  const std::string path = dir + "/r.toml";
  {
    std::ofstream f(path);
    f << wheely_text() << "";
  }
  std::string t = wheely_text();
  t.replace(t.find("\"wheely.urdf\""), 13, "\"none.urdf\"");
  {
    std::ofstream f(path);
    f << t;
  }
  EXPECT_NE(test::error_of([&] { load_robot(path); }).find(dir + "/none.urdf"), std::string::npos);
}

TEST(RobotFile, PoliciesOfOneUrdfMixOnlyWhenDrivenAlike) {
  const robot::Model bare = robot::load_urdf(kRobots + "/wheely.urdf");
  const robot::Model with = load_robot(kRobots + "/wheely.toml");
  // Wheely's file restates the bare URDF's conventions: policies made before robot files mix with its runs.
  EXPECT_TRUE(same_drive(bare, with));
  EXPECT_EQ(contact_roles(bare), contact_roles(with));
  EXPECT_EQ(contact_roles(with).fall.size(), 5u);  // the base and the four upper legs
  const std::string pose = "default_pose_deg = [-5, 30, -60, 5, -30, 60, -5, 30, -60, 5, -30, 60]\n";
  EXPECT_FALSE(same_drive(with, load_text(wheely_text("[joints]\ndefault_pose_deg = [-5, 31, -60, 5, -30, 60, -5, "
                                                      "30, -60, 5, -30, 60]\n", pose))));
  const std::string fall = "fall = [\"base\", \"FL_upper_leg\", \"FR_upper_leg\", \"BL_upper_leg\", \"BR_upper_leg\"]\n";
  EXPECT_FALSE(same_drive(with, load_text(wheely_text("[contacts]\nfall = [\"base\"]\n", fall))));
  // Gains are settings, recorded and compared as such, not part of how the joints are driven here.
  EXPECT_TRUE(same_drive(with, load_text(wheely_text("[gains]\nleg_kp = 30\n", "leg_kp = 20\n"))));
}
