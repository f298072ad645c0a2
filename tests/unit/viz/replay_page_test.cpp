// The replay page (lib/viz/replay_page): the same replay gives the same bytes, and nothing in its data (labels
// with markup or control characters, a script with "</script>") can close a <script> early.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "robot/model.hpp"
#include "viz/replay.hpp"
#include "viz/replay_page.hpp"
#include "../test_support.hpp"

using namespace wh;

namespace {

// Two frames of the shipped robot with every joint at `angle`, labelled with markup and a tab.
viz::Replay sample(double angle) {
  viz::Replay r;
  r.source = "in</script>.mp";
  r.format = "wheely.trajectory";
  r.controller = "wheely-sim";
  r.model = *wh::test::wheely();
  std::vector<std::string> names;
  for (const robot::Joint& j : r.model.joints) names.push_back(j.name);
  const viz::PoseSolver solver(r.model, names, "test");
  viz::StepPose pose;
  pose.joint_pos.assign(names.size(), angle);
  for (int f = 0; f < 2; ++f) {
    viz::Frame frame;
    frame.t = 0.02 * f;
    frame.bodies = solver.link_poses(pose);
    frame.terrain_kind = f ? "<b>\tflat" : "flat";
    r.frames.push_back(frame);
  }
  r.goal = std::array<double, 3>{1, 0, 0};
  return r;
}

}  // namespace

TEST(ReplayPage, PageIsDeterministicAndScriptSafe) {
  const std::string three = "var THREE = {}; var s = '</script><b>';";
  const std::string a = viz::replay_html(sample(0.1), three), b = viz::replay_html(sample(0.1), three);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, viz::replay_html(sample(0.2), three)) << "the pose reaches the page";
  size_t closes = 0;
  for (size_t at = a.find("</script"); at != std::string::npos; at = a.find("</script", at + 1)) ++closes;
  EXPECT_EQ(closes, 4u);  // the error trap, the data, three.js and the player
  EXPECT_NE(a.find("<\\/script><b>"), std::string::npos);
  EXPECT_NE(a.find("\"\\u003cb\\u003e\\u0009flat\""), std::string::npos) << "a label's markup and tab escaped";
  EXPECT_NE(a.find("<title>Wheely replay: wheely-sim, episode 0</title>"), std::string::npos);
}
